#pragma once
// The /metrics endpoint of a running pipeline, from the configuration's [metrics] table: the
// same few lines start it in the live daemon and in a replay.

#include <iostream>
#include <memory>

#include <boost/asio/io_context.hpp>

#include "daemon/config/daemon_config.hpp"
#include "daemon/metrics/metrics_server.hpp"
#include "daemon/metrics/metrics_text.hpp"
#include "daemon/pipeline/pipeline.hpp"

#ifndef RIMUD_VERSION
#define RIMUD_VERSION "unknown"
#endif

namespace rimu::daemon {

// nullptr when [metrics] listen is not set; throws std::runtime_error when it cannot listen.
inline std::unique_ptr<metrics::MetricsServer> start_metrics_endpoint(boost::asio::io_context& io,
                                                                      const DaemonConfig& config,
                                                                      const Pipeline& pipeline, std::ostream& log) {
  if (!config.metrics.enabled()) return nullptr;
  metrics::ServerSettings settings;
  settings.address = config.metrics.address;
  settings.port = config.metrics.port;
  auto server = std::make_unique<metrics::MetricsServer>(
      io, settings,
      [&pipeline](metrics::TextFormat format, const metrics::EndpointCounters& counters, std::string& page) {
        metrics::render(pipeline, metrics::BuildInfo{RIMUD_VERSION}, counters, format, page);
      });
  server->start();
  const bool v6 = settings.address.find(':') != std::string::npos;
  log << "rimud: metrics: serving http://" << (v6 ? "[" : "") << settings.address << (v6 ? "]" : "") << ":"
      << server->port() << "/metrics" << std::endl;
  return server;
}

}  // namespace rimu::daemon
