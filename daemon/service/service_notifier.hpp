// The daemon's side of systemd's Type=notify contract: READY=1 once sources are open and the
// socket listens, STATUS= one-line summaries, WATCHDOG=1 from the processing loop so that a
// stalled pipeline (not merely a live process) is what systemd restarts.
// Outside systemd (no NOTIFY_SOCKET) every call is a cheap no-op.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace rimu::daemon {

class ServiceNotifier {
 public:
  using Clock = std::chrono::steady_clock;

  // Reads WATCHDOG_USEC / WATCHDOG_PID once (sd_watchdog_enabled).
  ServiceNotifier();

  void ready(std::string_view status);  // READY=1 and STATUS=status in one datagram
  void status(std::string_view text);   // STATUS=text (newlines replaced: one line)
  void stopping();                      // STOPPING=1, before an orderly shutdown
  // RELOADING=1 with MONOTONIC_USEC= (CLOCK_MONOTONIC now, as systemd.service(5) asks of a
  // reload), before the configuration is read again; ready() ends the reload.
  void reloading();

  // WATCHDOG=1 at most once per half of WATCHDOG_USEC, so calling it every epoch is cheap.
  // Returns true when a keep-alive was actually sent.
  bool watchdog() { return watchdog(Clock::now()); }
  bool watchdog(Clock::time_point now);

  bool watchdog_enabled() const { return watchdog_interval_us_ > 0; }
  // Half of WATCHDOG_USEC (0 when the watchdog is off): the minimum spacing of keep-alives.
  std::uint64_t watchdog_interval_us() const { return watchdog_interval_us_; }
  std::uint64_t watchdog_pings_sent() const { return watchdog_pings_sent_; }

 private:
  std::uint64_t watchdog_interval_us_ = 0;
  std::uint64_t watchdog_pings_sent_ = 0;
  bool pinged_once_ = false;
  Clock::time_point last_ping_{};
};

}  // namespace rimu::daemon
