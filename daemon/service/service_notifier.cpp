#include "daemon/service/service_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <time.h>

#include <algorithm>
#include <string>

namespace rimu::daemon {
namespace {

// STATUS= is one line of the service manager's state; a newline would end the assignment.
std::string one_line(std::string_view text) {
  std::string s(text);
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

}  // namespace

ServiceNotifier::ServiceNotifier() {
  std::uint64_t watchdog_usec = 0;
  // 0 keeps WATCHDOG_USEC in the environment: harmless, and lets a test inspect it.
  if (sd_watchdog_enabled(0, &watchdog_usec) > 0 && watchdog_usec > 0) {
    // Half the period, as sd_watchdog_enabled(3) recommends: one late epoch is not a restart.
    watchdog_interval_us_ = std::max<std::uint64_t>(watchdog_usec / 2, 1);
  }
}

void ServiceNotifier::ready(std::string_view status) { sd_notify(0, ("READY=1\nSTATUS=" + one_line(status)).c_str()); }

void ServiceNotifier::status(std::string_view text) { sd_notify(0, ("STATUS=" + one_line(text)).c_str()); }

void ServiceNotifier::stopping() { sd_notify(0, "STOPPING=1"); }

void ServiceNotifier::reloading() {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  const auto usec =
      static_cast<std::uint64_t>(now.tv_sec) * 1'000'000U + static_cast<std::uint64_t>(now.tv_nsec) / 1000U;
  sd_notify(0, ("RELOADING=1\nMONOTONIC_USEC=" + std::to_string(usec)).c_str());
}

bool ServiceNotifier::watchdog(Clock::time_point now) {
  if (watchdog_interval_us_ == 0) return false;
  if (pinged_once_ && now - last_ping_ < std::chrono::microseconds(watchdog_interval_us_)) return false;
  pinged_once_ = true;
  last_ping_ = now;
  ++watchdog_pings_sent_;
  sd_notify(0, "WATCHDOG=1");
  return true;
}

}  // namespace rimu::daemon
