#pragma once
// Reads a scenario TOML file (docs/sim.md, "Scenario files") into a checked Scenario. Nothing
// is simulated or written here, so a bad file is refused before any output exists.

#include <optional>
#include <string>

#include "tools/sim/scenario.hpp"

namespace rimu::sim {

// Command-line replacements for values of [scenario], applied before any check that depends
// on them (a fault's onset is checked against the duration in effect).
struct ScenarioOverrides {
  std::optional<double> duration_s;
  std::optional<double> rate_hz;
  // Where [motion] real_data_csv paths are found (rimu-sim reads RIMU_REAL_DATA_DIR): the
  // real-data folder of shared/, kept outside the repository.
  std::optional<std::string> real_data_dir;
};

// Throws ScenarioError (file, line, table, key, reason) for anything the format does not
// allow: unknown keys, wrong types, values out of range, inconsistent values, a bad trajectory
// CSV. Throws ScenarioUnreadable when the file (or its CSV) cannot be opened.
Scenario load_scenario(const std::string& path, const ScenarioOverrides& overrides = {});

// The same, from text in memory (tests); `path` names it in messages and anchors the
// trajectory CSV's relative path.
Scenario parse_scenario(const std::string& text, const std::string& path, const ScenarioOverrides& overrides = {});

}  // namespace rimu::sim
