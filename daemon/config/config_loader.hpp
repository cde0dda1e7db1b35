#pragma once
// TOML (toml++) to DaemonConfig. Every key is optional and has the default of
// daemon_config.hpp; unknown keys, wrong types, values out of range, duplicate nodes or CAN
// identifiers and unusable sources are errors naming the key and its line. All problems of a
// file are collected and thrown together as one ConfigError.

#include <string>
#include <string_view>

#include "daemon/config/config_error.hpp"
#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

// Throws ConfigError (a missing or unreadable file is a problem with line 0).
DaemonConfig load_config_file(const std::string& path);
// `origin` names the text in messages (a file name).
DaemonConfig load_config_text(std::string_view toml_text, const std::string& origin);

// The configuration `rimud --replay LOG` runs with when no --config is given: an empty file,
// so protocol.md's cone, 100 Hz, base 0x100, 0.01 m/s^2, one source "can0" carrying every node.
DaemonConfig embedded_default_config();

}  // namespace rimu::daemon
