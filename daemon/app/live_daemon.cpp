#include "daemon/app/live_daemon.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <system_error>
#include <vector>

#include <boost/asio/signal_set.hpp>

#include "daemon/app/config_reload.hpp"
#include "daemon/app/health_outputs.hpp"
#include "daemon/app/health_service.hpp"
#include "daemon/app/journal_nodes.hpp"
#include "daemon/app/metrics_endpoint.hpp"
#include "daemon/app/server_settings.hpp"
#include "daemon/app/stderr_writer.hpp"
#include "daemon/app/termination_signals.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/config/config_render.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "daemon/pipeline/schedule_clock.hpp"
#include "daemon/recorder/recorder.hpp"
#include "daemon/service/health_journal.hpp"
#include "daemon/service/privilege_drop.hpp"
#include "daemon/service/service_notifier.hpp"
#include "drivers/transport/host_clock.hpp"
#include "drivers/transport/serial_slcan_source.hpp"
#include "drivers/transport/socketcan_source.hpp"
#include "replay/virtual_source.hpp"

namespace rimu::daemon {
namespace {

HostClockReading read_host_clocks() { return read_clock_pair(drivers::monotonic_now_ns, drivers::realtime_now_ns); }

std::unique_ptr<drivers::FrameSource> make_source(boost::asio::io_context& io, const SourceConfig& s,
                                                  std::uint16_t index) {
  if (s.kind == SourceKind::virtual_stream) {
    auto source = std::make_unique<replay::VirtualSource>(io, s.name, index);
    // Read-write (fifo(7): never blocks on Linux), so the FIFO neither holds the start up
    // waiting for a writer nor reads as ended between one writer and the next.
    const int fd = ::open(s.path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      std::cerr << "rimud: source " << s.name << ": cannot open " << s.path << ": "
                << std::generic_category().message(errno) << std::endl;
    } else {
      source->attach_stream(fd);
    }
    return source;
  }
  if (s.kind == SourceKind::socketcan) {
    drivers::SocketCanConfig c;
    c.interface = s.interface;
    return std::make_unique<drivers::SocketCanSource>(io, c, index);
  }
  drivers::SerialSlcanConfig c;
  c.port = s.port;
  c.baud = s.baud;
  c.bitrate = drivers::slcan_bitrate_from_bps(s.bitrate_bps).value_or(drivers::kDefaultSlcanBitrate);
  return std::make_unique<drivers::SerialSlcanSource>(io, c, index);
}

class LiveDaemon {
 public:
  LiveDaemon(const DaemonConfig& config, const CommandLine& cl)
      : config_(config),
        cl_(cl),
        clock_(read_host_clocks()),
        pipeline_(config_),
        outputs_(pipeline_),
        service_(pipeline_, nullptr, [this](nlohmann::json& s) { s["log"] = log_.stats_object(); }),
        deadline_timer_(io_),
        flush_timer_(io_),
        watchdog_timer_(io_),
        signals_(io_, SIGTERM, SIGINT, SIGHUP) {}

  int run();

 private:
  void on_frame(const drivers::ReceivedFrame& frame);
  void on_epoch(const EpochReport& report);
  void arm_deadline();
  void arm_flush();
  void arm_watchdog();
  void wait_signal();
  void on_hangup();
  void apply_reload(ReloadPlan& plan);
  void open_recorder();
  std::string running_status() const;
  void shutdown(const char* why);
  std::string summary() const;
  std::int64_t schedule_now_ns();

  // First in, last out: every line the daemon logs goes through it, off the io thread.
  StderrWriter log_;
  DaemonConfig config_;
  const CommandLine& cl_;
  boost::asio::io_context io_;
  ScheduleClock clock_;
  Pipeline pipeline_;
  HealthOutputs outputs_;
  std::unique_ptr<Recorder> recorder_;
  PipelineHealthService service_;
  std::unique_ptr<HealthServer> server_;
  std::unique_ptr<HealthJournal> journal_;  // under systemd only: transitions to journald
  std::unique_ptr<metrics::MetricsServer> metrics_;
  std::vector<std::unique_ptr<drivers::FrameSource>> sources_;
  ServiceNotifier notifier_;
  boost::asio::steady_timer deadline_timer_;
  std::optional<std::int64_t> armed_deadline_ns_;
  boost::asio::steady_timer flush_timer_;
  boost::asio::steady_timer watchdog_timer_;
  std::uint64_t frames_since_ping_ = 0;
  std::uint64_t epochs_since_ping_ = 0;
  boost::asio::signal_set signals_;
  std::int64_t trigger_ns_ = 0;
  bool stopping_ = false;
  std::string config_text_;  // the effective configuration, to tell a SIGHUP what changed
};

// The recorder logs the frame's wall-clock stamp; the pipeline gets it on the schedule clock.
void LiveDaemon::on_frame(const drivers::ReceivedFrame& frame) {
  if (recorder_) recorder_->record_frame(frame);
  ++frames_since_ping_;
  const HostClockReading now = read_host_clocks();
  drivers::ReceivedFrame scheduled = frame;
  scheduled.host_time_ns = clock_.frame_time_ns(frame.host_time_ns, now);
  pipeline_.set_wall_offset_ns(clock_.wall_offset_ns(now));
  trigger_ns_ = scheduled.host_time_ns;
  pipeline_.receive(scheduled);
  arm_deadline();
}

std::int64_t LiveDaemon::schedule_now_ns() {
  const HostClockReading now = read_host_clocks();
  clock_.observe(now);
  pipeline_.set_wall_offset_ns(clock_.wall_offset_ns(now));
  return clock_.now_ns(now);
}

void LiveDaemon::on_epoch(const EpochReport& report) {
  outputs_.on_epoch(report);
  ++epochs_since_ping_;
  pipeline_.record_push_latency(clock_.at_monotonic_ns(drivers::monotonic_now_ns()) - trigger_ns_);
}

// The latency budget of the next epoch runs out even when no frame comes (every node
// silent): a timer then emits it, so stale sensors are reported on time.
void LiveDaemon::arm_deadline() {
  const std::optional<std::int64_t> deadline = pipeline_.next_deadline_ns();
  if (!deadline || deadline == armed_deadline_ns_) return;
  armed_deadline_ns_ = deadline;
  const std::int64_t delay_ns =
      std::max<std::int64_t>(0, *deadline - clock_.at_monotonic_ns(drivers::monotonic_now_ns()));
  deadline_timer_.expires_after(std::chrono::nanoseconds(delay_ns));
  deadline_timer_.async_wait([this, d = *deadline](const boost::system::error_code& ec) {
    if (ec || stopping_ || armed_deadline_ns_ != d) return;
    armed_deadline_ns_.reset();
    trigger_ns_ = d;
    pipeline_.advance(std::max(schedule_now_ns(), d));
    arm_deadline();
  });
}

void LiveDaemon::arm_flush() {
  flush_timer_.expires_after(std::chrono::milliseconds(config_.recorder.flush_interval_ms));
  flush_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) return;
    if (recorder_) {
      recorder_->flush();
      if (const std::optional<std::string> m = recorder_->overflow_report()) std::cerr << "rimud: " << *m << std::endl;
    }
    arm_flush();
  });
}

// The keep-alive comes from a timer on the loop that does all the work, so a blocked loop
// misses it; and it is withheld while frames arrive but no epoch comes out, a pipeline that
// has stopped. A silent bus (nodes not powered yet, every node gone) is no stall: the loop
// answers the socket and reports the sensors stale, so it keeps systemd's watchdog fed.
void LiveDaemon::arm_watchdog() {
  if (!notifier_.watchdog_enabled()) return;
  watchdog_timer_.expires_after(std::chrono::microseconds(notifier_.watchdog_interval_us()));
  watchdog_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) return;
    if (epochs_since_ping_ > 0 || frames_since_ping_ == 0) notifier_.watchdog();
    epochs_since_ping_ = 0;
    frames_since_ping_ = 0;
    arm_watchdog();
  });
}

void LiveDaemon::wait_signal() {
  signals_.async_wait([this](const boost::system::error_code& ec, int signal) {
    if (ec) return;
    if (signal == SIGHUP) {
      on_hangup();
      wait_signal();
    } else {
      shutdown(signal == SIGTERM ? "SIGTERM" : "SIGINT");
    }
  });
}

// systemctl reload (ExecReload= sends SIGHUP): RELOADING=1, the recorder's files reopened
// (logrotate), the configuration file read again and applied where a reload can
// (config_reload.hpp), READY=1 with the outcome in STATUS=. A file that does not load, or a
// change only a restart applies, keeps the running configuration and says why.
void LiveDaemon::on_hangup() {
  notifier_.reloading();
  if (recorder_) {
    recorder_->reopen();
    std::cerr << "rimud: SIGHUP: recorder files reopened" << std::endl;
  }
  std::string outcome;
  if (cl_.config_path) {
    ReloadPlan plan = plan_reload(config_, *cl_.config_path);
    if (plan.outcome == ReloadPlan::Outcome::apply) apply_reload(plan);
    std::cerr << "rimud: reload: " << plan.message << std::endl;
    outcome = plan.outcome == ReloadPlan::Outcome::apply || plan.outcome == ReloadPlan::Outcome::unchanged
                  ? "; reload: " + plan.message
                  : "; reload refused: " + plan.message;
  }
  notifier_.ready(running_status() + outcome);
}

void LiveDaemon::apply_reload(ReloadPlan& plan) {
  try {
    pipeline_.apply_health_settings(*plan.fresh);
  } catch (const ConfigError& e) {
    plan.outcome = ReloadPlan::Outcome::invalid;
    plan.message = *cl_.config_path + ": the health engine refused it, running configuration kept: " + e.what();
    return;
  }
  config_ = std::move(*plan.fresh);
  config_text_ = effective_config_toml(config_);
  if (plan.recorder_changed) {
    outputs_.record_to(nullptr);
    service_.set_recorder(nullptr);
    if (recorder_) recorder_->flush();
    recorder_.reset();
    flush_timer_.cancel();
    open_recorder();
  }
}

void LiveDaemon::open_recorder() {
  if (!config_.recorder.enabled) return;
  std::vector<std::string> names = config_.source_names();
  recorder_ = std::make_unique<Recorder>(config_.recorder, std::move(names));
  outputs_.record_to(recorder_.get());
  service_.set_recorder(recorder_.get());
  arm_flush();
}

std::string LiveDaemon::running_status() const {
  std::ostringstream status;
  status << "reading " << sources_.size() << " source(s), " << config_.node_count << " nodes at "
         << config_.sample_rate_hz << " Hz";
  return status.str();
}

void LiveDaemon::shutdown(const char* why) {
  if (stopping_) return;
  stopping_ = true;
  notifier_.stopping();
  std::cerr << "rimud: " << why << ": shutting down (" << summary() << ")" << std::endl;
  // The last word (journal, watchers) is the state the signal found: written before the
  // sources stop, whose going down it must not report.
  outputs_.write_final();
  for (auto& s : sources_) s->stop();
  deadline_timer_.cancel();
  flush_timer_.cancel();
  watchdog_timer_.cancel();
  if (recorder_) recorder_->drain();
  if (server_) server_->stop();
  if (metrics_) metrics_->stop();
  boost::system::error_code ignored;
  signals_.cancel(ignored);
  // From here to exit no handler waits: a further SIGTERM stays pending, not fatal.
  block_termination_signals();
  io_.stop();
}

std::string LiveDaemon::summary() const {
  std::string s = std::to_string(pipeline_.epochs()) + " epochs";
  if (pipeline_.has_health()) {
    int ok = 0;
    int faulty = 0;
    for (int k = 0; k < config_.node_count; ++k) {
      const fdi::SensorState st = pipeline_.health().sensors[static_cast<std::size_t>(k)].state;
      ok += st == fdi::SensorState::ok ? 1 : 0;
      faulty += st == fdi::SensorState::faulty ? 1 : 0;
    }
    s += ", " + std::to_string(ok) + " ok, " + std::to_string(faulty) + " faulty";
  }
  return s;
}

int LiveDaemon::run() {
  // signals_ exists: what main held blocked is taken by it now, handled once the loop runs.
  unblock_termination_signals();
  config_text_ = effective_config_toml(config_);
  pipeline_.set_epoch_listener([this](const EpochReport& r) { on_epoch(r); });
  pipeline_.set_setup_listener([](const SetupWarning& w) { std::cerr << "rimud: setup: " << w.message << std::endl; });

  for (std::size_t i = 0; i < config_.sources.size(); ++i) {
    const auto index = static_cast<std::uint16_t>(i);
    sources_.push_back(make_source(io_, config_.sources[i], index));
    drivers::FrameSource& s = *sources_.back();
    s.on_frame([this](const drivers::ReceivedFrame& f) { on_frame(f); });
    s.on_status([this, index](const std::string& name, const drivers::SourceStatus& st) {
      // Stopping the sources at shutdown is no news: the final HEALTH is the state before.
      if (stopping_) return;
      pipeline_.note_source_status(index, st);
      std::cerr << "rimud: source " << name << ": " << drivers::to_string(st.state)
                << (st.error.empty() ? "" : " (" + st.error + ")") << std::endl;
    });
    pipeline_.attach_source(index, &s);
    s.start();
  }

  if (config_.socket.enabled) {
    HealthServerSettings settings = server_settings(config_);
    if (cl_.socket_path) settings.unix_path = *cl_.socket_path;
    try {
      server_ = std::make_unique<HealthServer>(io_, settings, service_);
      server_->start();
    } catch (const std::exception& e) {
      std::cerr << "rimud: health socket: " << e.what() << std::endl;
      return kExitUnavailable;
    }
    outputs_.publish_to(server_.get());
  }
  try {
    metrics_ = start_metrics_endpoint(io_, config_, pipeline_, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "rimud: " << e.what() << std::endl;
    return kExitUnavailable;
  }

  if (stderr_is_journal()) {
    journal_ = std::make_unique<HealthJournal>(journal_nodes(config_));
    outputs_.journal_to(journal_.get());
  }

  // Devices and the socket are open: nothing further needs root.
  if (!config_.user.empty()) {
    try {
      const PrivilegeDropResult r = drop_privileges_to(config_.user);
      if (r.dropped) std::cerr << "rimud: " << r.detail << std::endl;
    } catch (const std::exception& e) {
      std::cerr << "rimud: " << e.what() << std::endl;
      return kExitConfigError;
    }
  }
  // Opened as the user the daemon runs as, so SIGHUP can reopen them.
  open_recorder();
  wait_signal();
  notifier_.ready(running_status());
  notifier_.watchdog();
  arm_watchdog();
  std::cerr << "rimud: running (" << config_.origin << ")" << std::endl;
  pipeline_.check_setup(0);  // the configuration's unit hints, before any frame
  io_.run();
  return 0;
}

}  // namespace

int run_daemon(const DaemonConfig& config, const CommandLine& command_line) {
  try {
    LiveDaemon daemon(config, command_line);
    const int status = daemon.run();
    block_termination_signals();  // before the signal set goes with the daemon
    return status;
  } catch (const ConfigError& e) {
    std::cerr << e.what() << std::endl;
    return kExitConfigError;
  }
}

}  // namespace rimu::daemon
