#pragma once
// Settings that load but are probably typed in the wrong unit: a latency budget in
// microseconds that is under one sample period (milliseconds meant?), a sigma in m/s^2 that
// is a tenth of a g or more (mg meant?) or below what any MEMS accelerometer reaches (g
// meant?), a sample rate under 10 Hz (kHz meant?). Each can be deliberate on some rig, so
// they are warnings the daemon runs with and reports (setup_check.hpp), not errors. A cone
// angle in radians is refused by the loader instead (settings_tables.cpp says why).

#include <string>
#include <vector>

#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

struct UnitHint {
  std::string key;         // "alignment.latency_budget_us"
  std::string message;     // what is odd, and the value in the unit that was probably meant
  std::string suggestion;  // the value to set if the guess is right; empty when none
};

std::vector<UnitHint> unit_hints(const DaemonConfig& config);

}  // namespace rimu::daemon
