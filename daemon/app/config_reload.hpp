#pragma once
// What `systemctl reload rimud` (SIGHUP) does with the configuration file: read it again and
// decide. A file that does not load keeps the running configuration. A valid one that differs
// only in runtime-changeable keys is applied: the [fdi] table, [noise], [geometry], each
// node's axis and sigma (the health engine is rebuilt, its latched faults carried over) and
// the [recorder] (its files reopened under the new settings). Any other difference (the
// sensors, their identifiers, sources, rates, alignment, the socket, the user) needs a
// restart: nothing is applied and the message names those keys. docs/daemon.md, "Reload".

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

// Dotted paths of every setting whose value differs ("fdi.persistence_k", "node[3].axis",
// "source[0].interface"), as in the CONFIG object; origin is not a setting.
std::vector<std::string> changed_keys(const DaemonConfig& running, const DaemonConfig& fresh);

// Whether a reload can apply a change of `key` (a path from changed_keys) without a restart.
bool runtime_changeable(std::string_view key);

struct ReloadPlan {
  enum class Outcome { unchanged, apply, needs_restart, invalid };
  Outcome outcome = Outcome::unchanged;
  std::vector<std::string> changed;       // every key that differs
  std::vector<std::string> restart_only;  // those of them a reload cannot apply
  bool recorder_changed = false;          // some recorder.* key among `changed`
  std::optional<DaemonConfig> fresh;      // apply: the configuration to run with
  std::string message;                    // one line for stderr, the journal and STATUS=
};

// Reads `path` and compares it with what runs. Never throws for a bad file: that is
// Outcome::invalid, with the loader's complaint in the message.
ReloadPlan plan_reload(const DaemonConfig& running, const std::string& path);

}  // namespace rimu::daemon
