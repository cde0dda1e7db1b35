#pragma once
// What the health socket asks the daemon (HealthProvider of daemon/server/health_server.hpp),
// answered from the running pipeline: HEALTH, STATS (with the recorder's and a replay's
// counters when there are any), CONFIG, and ?RESET of a latched fault.

#include <functional>

#include <nlohmann/json.hpp>

#include "daemon/pipeline/pipeline.hpp"
#include "daemon/recorder/recorder.hpp"
#include "daemon/server/health_server.hpp"

namespace rimu::daemon {

class PipelineHealthService final : public HealthProvider {
 public:
  using ExtraStats = std::function<void(nlohmann::json& stats)>;

  PipelineHealthService(Pipeline& pipeline, const Recorder* recorder, ExtraStats extra = {});

  // The recorder is opened after the privilege drop, so after the service exists.
  void set_recorder(const Recorder* recorder) { recorder_ = recorder; }

  nlohmann::json health() override;
  nlohmann::json stats() override;
  nlohmann::json config() override;
  ResetOutcome reset(int sensor_id_1based, const PeerCredentials& peer) override;

 private:
  Pipeline& pipeline_;
  const Recorder* recorder_;
  ExtraStats extra_;
};

}  // namespace rimu::daemon
