#pragma once
// The effective configuration printed back: as TOML for `rimud --check-config` (a file that
// loads to the same configuration, every default written out) and as the CONFIG object of
// docs/protocol.md (`?CONFIG;`).

#include <string>

#include <nlohmann/json.hpp>

#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

std::string effective_config_toml(const DaemonConfig& config);

// {"class":"CONFIG", "origin":..., "imu":{...}, ..., "node":[...], "source":[...]}: the same
// tables as the TOML, plus each node's source and whether its axis is the cone's.
nlohmann::json config_object(const DaemonConfig& config);

}  // namespace rimu::daemon
