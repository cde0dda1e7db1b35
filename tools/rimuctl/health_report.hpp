// What rimuctl prints for people (the --json forms print the objects as they came).
// Tolerant of fields it does not know and of fields that are missing ("-"): the daemon may
// be newer than rimuctl (protocol minor versions add fields).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rimu::rimuctl {

// A HEALTH object as a table: a summary, the group-level fault view, then one row a sensor.
std::string render_health_table(const nlohmann::json& health);
// A HEALTH object as one line, for `rimuctl watch`.
std::string render_health_line(const nlohmann::json& health);
// Any object (STATS, CONFIG) as sorted `dotted.key  value` lines.
std::string render_flat(const nlohmann::json& object);

}  // namespace rimu::rimuctl
