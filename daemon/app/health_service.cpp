#include "daemon/app/health_service.hpp"

#include <iostream>

#include "daemon/config/config_render.hpp"
#include "daemon/json/health_json.hpp"

namespace rimu::daemon {

PipelineHealthService::PipelineHealthService(Pipeline& pipeline, const Recorder* recorder, ExtraStats extra)
    : pipeline_(pipeline), recorder_(recorder), extra_(std::move(extra)) {}

nlohmann::json PipelineHealthService::health() { return health_object(pipeline_); }

nlohmann::json PipelineHealthService::stats() {
  nlohmann::json s = stats_object(pipeline_);
  if (recorder_ != nullptr) s["recorder"] = recorder_->stats_object();
  if (extra_) extra_(s);
  return s;
}

nlohmann::json PipelineHealthService::config() { return config_object(pipeline_.config()); }

ResetOutcome PipelineHealthService::reset(int sensor_id_1based, const PeerCredentials& peer) {
  std::string message;
  const bool ok = pipeline_.reset_sensor(sensor_id_1based, message);
  // A reset changes what the daemon will call faulty: leave a trace of who asked.
  std::cerr << "rimud: ?RESET sensor " << sensor_id_1based << " from "
            << (peer.known ? "pid " + std::to_string(peer.pid) + " uid " + std::to_string(peer.uid)
                           : std::string("tcp"))
            << ": " << message << std::endl;
  return ResetOutcome{ok, message};
}

}  // namespace rimu::daemon
