#include "daemon/app/replay_run.hpp"
#include "daemon/app/termination_signals.hpp"

#include <csignal>
#include <memory>
#include <optional>
#include <system_error>
#include <vector>

#include <boost/asio/signal_set.hpp>

#include "daemon/app/health_outputs.hpp"
#include "daemon/app/epoch_csv.hpp"
#include "daemon/app/health_service.hpp"
#include "daemon/app/replay_summary.hpp"
#include "daemon/app/metrics_endpoint.hpp"
#include "daemon/app/server_settings.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/json/health_json.hpp"
#include "replay/journal_replay.hpp"
#include "replay/log_replay.hpp"
#include "replay/virtual_source.hpp"

namespace rimu::daemon {
namespace {

// The shutdown half both replays share: SIGINT/SIGTERM end a replay early as if the log had
// ended; with --hold they end the serving afterwards.
class ReplayLifetime {
 public:
  ReplayLifetime(boost::asio::io_context& io, std::function<void()> on_signal)
      : signals_(io, SIGINT, SIGTERM), on_signal_(std::move(on_signal)) {
    wait();
    unblock_termination_signals();  // main blocked them until this handler existed
  }
  ~ReplayLifetime() { block_termination_signals(); }
  ReplayLifetime(const ReplayLifetime&) = delete;
  ReplayLifetime& operator=(const ReplayLifetime&) = delete;
  void cancel() {
    boost::system::error_code ignored;
    signals_.cancel(ignored);
  }

 private:
  void wait() {
    signals_.async_wait([this](const boost::system::error_code& ec, int) {
      if (ec) return;
      on_signal_();
      wait();
    });
  }
  boost::asio::signal_set signals_;
  std::function<void()> on_signal_;
};

int replay_journal(const CommandLine& cl, std::FILE* out, std::ostream& err) {
  boost::asio::io_context io;
  std::optional<replay::JournalReplay> replay;
  try {
    replay.emplace(io, *cl.replay_path, cl.speed);
  } catch (const std::exception& e) {
    err << "rimud: " << e.what() << "\n";
    return kExitNoInput;
  }

  // A journal has no pipeline behind it: the socket serves the recorded objects.
  class JournalService final : public HealthProvider {
   public:
    JournalService(const replay::JournalReplay& r, std::string path) : r_(r), path_(std::move(path)) {}
    nlohmann::json health() override {
      if (!r_.last_health().is_null()) return r_.last_health();
      return nlohmann::json{{"class", "HEALTH"}, {"time", nullptr}, {"epoch", 0}, {"sensors", nlohmann::json::array()}};
    }
    nlohmann::json stats() override {
      const replay::JournalCounts& c = r_.counts();
      return nlohmann::json{{"class", "STATS"},
                            {"replay",
                             {{"journal", path_},
                              {"lines", c.lines},
                              {"health_objects", c.health_objects},
                              {"blank", c.blank},
                              {"malformed", c.malformed}}}};
    }
    nlohmann::json config() override {
      return nlohmann::json{{"class", "CONFIG"}, {"origin", path_}, {"journal", true}};
    }
    ResetOutcome reset(int, const PeerCredentials&) override {
      return ResetOutcome{false, "a journal being played back has no health engine to reset"};
    }

   private:
    const replay::JournalReplay& r_;
    std::string path_;
  } service(*replay, *cl.replay_path);

  std::unique_ptr<HealthServer> server;
  if (cl.socket_path) {
    try {
      server = std::make_unique<HealthServer>(io, replay_server_settings(embedded_default_config(), *cl.socket_path),
                                              service);
      server->start();
    } catch (const std::exception& e) {
      err << "rimud: health socket: " << e.what() << "\n";
      return kExitUnavailable;
    }
  }
  std::uint64_t epoch = 0;
  std::string line;
  bool ended = false;
  auto finish = [&] {
    if (ended) return;
    ended = true;
    replay->stop();
    const replay::JournalCounts& c = replay->counts();
    err << "rimud: replayed journal " << *cl.replay_path << ": " << c.lines << " lines, " << c.health_objects
        << " HEALTH objects, " << c.malformed << " malformed lines\n"
        << replay->problem_report();
    if (!cl.hold && server) server->stop();
  };
  ReplayLifetime lifetime(io, [&] {
    finish();
    if (server) server->stop();
    io.stop();
  });
  replay->start(
      [&](const nlohmann::json& health) {
        line = health.dump();
        line += '\n';
        std::fwrite(line.data(), 1, line.size(), out);
        std::fflush(out);
        if (server) server->publish(health, true, health.value("epoch", ++epoch));
      },
      [&] {
        finish();
        if (!cl.hold) {
          lifetime.cancel();
          io.stop();
        }
      });
  io.run();
  return 0;
}

}  // namespace

int run_replay(const CommandLine& cl, std::FILE* out, std::ostream& err) {
  const std::string& path = *cl.replay_path;
  if (replay::looks_like_journal(path)) {
    if (cl.epoch_csv_path) {
      err << "rimud: --epoch-csv: " << path
          << " is a health journal, which has no epochs to write; give a candump log\n";
      return kExitUsage;
    }
    return replay_journal(cl, out, err);
  }

  DaemonConfig config;
  try {
    config = cl.config_path ? load_config_file(*cl.config_path) : embedded_default_config();
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return kExitConfigError;
  }
  boost::asio::io_context io;
  std::optional<Pipeline> pipeline;
  try {
    pipeline.emplace(config);
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return kExitConfigError;
  }

  // One virtual source per configured source: the log's frames take the path a live
  // source's frames take.
  std::vector<std::unique_ptr<replay::VirtualSource>> sources;
  std::vector<replay::VirtualSource*> targets;
  std::vector<std::vector<std::string>> aliases;
  for (std::size_t i = 0; i < config.sources.size(); ++i) {
    const SourceConfig& s = config.sources[i];
    auto source = std::make_unique<replay::VirtualSource>(io, s.name, static_cast<std::uint16_t>(i));
    source->on_frame([&p = *pipeline](const drivers::ReceivedFrame& f) { p.receive(f); });
    source->on_status([&p = *pipeline, i](const std::string&, const drivers::SourceStatus& st) {
      p.note_source_status(static_cast<std::uint16_t>(i), st);
    });
    source->start();
    pipeline->attach_source(static_cast<std::uint16_t>(i), source.get());
    targets.push_back(source.get());
    std::vector<std::string> names{s.name};
    if (!s.interface.empty() && s.interface != s.name) names.push_back(s.interface);
    aliases.push_back(std::move(names));
    sources.push_back(std::move(source));
  }

  std::optional<replay::LogReplay> replay;
  try {
    replay.emplace(io, path, targets, aliases, cl.speed);
  } catch (const std::exception& e) {
    err << "rimud: " << e.what() << "\n";
    return kExitNoInput;
  }

  PipelineHealthService service(*pipeline, nullptr, [&](nlohmann::json& stats) {
    stats["replay"] = replay_stats_json(path, *replay, *pipeline);
  });
  HealthOutputs outputs(*pipeline);
  outputs.write_lines_to(out);
  std::unique_ptr<HealthServer> server;
  if (cl.socket_path) {
    try {
      server = std::make_unique<HealthServer>(io, replay_server_settings(config, *cl.socket_path), service);
      server->start();
    } catch (const std::exception& e) {
      err << "rimud: health socket: " << e.what() << "\n";
      return kExitUnavailable;
    }
    outputs.publish_to(server.get());
  }
  std::unique_ptr<metrics::MetricsServer> metrics_server;
  try {
    metrics_server = start_metrics_endpoint(io, config, *pipeline, err);
  } catch (const std::exception& e) {
    err << "rimud: " << e.what() << "\n";
    return kExitUnavailable;
  }
  std::optional<EpochCsv> epoch_csv;
  if (cl.epoch_csv_path) {
    try {
      epoch_csv.emplace(*cl.epoch_csv_path, config.node_count);
    } catch (const std::exception& e) {
      err << "rimud: " << e.what() << "\n";
      return kExitCantCreate;
    }
  }
  pipeline->set_epoch_listener([&](const EpochReport& r) {
    outputs.on_epoch(r);
    if (epoch_csv) epoch_csv->write(r, pipeline->engine());
  });
  pipeline->set_setup_listener([&err](const SetupWarning& w) { err << "rimud: setup: " << w.message << "\n"; });
  pipeline->check_setup(0);  // the configuration's unit hints, before any frame

  bool ended = false;
  int status = 0;
  auto finish = [&] {
    if (ended) return;
    ended = true;
    replay->stop();
    // The last word on the setup, with the whole log's counts, goes into the final HEALTH.
    pipeline->check_setup(pipeline->last_frame_ns());
    // No flush past the last frame: epochs after the nodes' last samples would only say
    // "stale" about a log that merely ended. The final state is the last epoch's.
    outputs.write_final();  // to the watchers too
    if (const std::optional<std::string> unreadable = unreadable_log_message(path, *replay)) {
      err << *unreadable;
      status = kExitDataError;
    } else {
      err << replay_summary(path, *replay, *pipeline);
    }
    if (!replay->read_error().empty()) {
      err << "rimud: reading " << path << " failed after " << replay->read_counts().lines
          << " lines: " << replay->read_error() << "\n";
      if (status == 0) status = kExitIoError;
    }
    if (epoch_csv) {
      try {
        epoch_csv->close();
      } catch (const std::exception& e) {
        err << "rimud: " << e.what() << "\n";
        if (status == 0) status = kExitIoError;
      }
    }
  };
  ReplayLifetime lifetime(io, [&] {
    finish();
    if (server) server->stop();
    if (metrics_server) metrics_server->stop();
    io.stop();
  });
  replay->start([&] {
    finish();
    // A log rimud could not read is no replay to keep serving.
    if (!cl.hold || status != 0) {
      if (server) server->stop();
      lifetime.cancel();
      io.stop();
    }
  });
  try {
    io.run();
  } catch (const std::exception& e) {
    err << "rimud: replay failed: " << e.what() << "\n";
    return kExitSoftware;
  }
  for (auto& s : sources) s->stop();
  return status;
}

}  // namespace rimu::daemon
