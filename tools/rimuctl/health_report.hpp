// What rimuctl prints for people (the --json forms print the objects as they came).
// Tolerant of fields it does not know and of fields that are missing ("-"): the daemon may
// be newer than rimuctl (protocol minor versions add fields, states and reasons, which are
// printed as they come).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rimu::rimuctl {

// A HEALTH object as a table: a summary, the group-level fault view, the bus, any setup
// warnings, then one row a sensor (state, reason, confidence, in use, sigma, the fault
// magnitude with its uncertainty and onset when the daemon reports them). `config`, the
// CONFIG object when rimuctl could get one, supplies each node's CAN ID and configured sigma
// (a sensor's own `sigma_mps2`, when HEALTH carries one, wins); null leaves them "-".
std::string render_health_table(const nlohmann::json& health, const nlohmann::json& config = nullptr);
// A HEALTH object as one line, for `rimuctl watch`: each sensor's state, and for the
// unhealthy its reason and fault magnitude (+/- its sigma when reported).
std::string render_health_line(const nlohmann::json& health);
// HEALTH's and STATS's `bus`: "ok; can0 up" or "BUS_OFF; can0 up; slcan RETRYING (bus_off): no device".
std::string render_bus(const nlohmann::json& bus);
// STATS grouped: the top-level counters, then a section per object, the sources as one
// column each (by name) and the nodes as one column each (1-based, by id).
std::string render_stats(const nlohmann::json& stats);
// CONFIG as `table.key  value` lines, CAN identifiers in hex (as rimud --check-config prints
// them), the sources and nodes as one column each.
std::string render_config(const nlohmann::json& config);
// Any object as sorted `dotted.key  value` lines (arrays 1-based), identifiers in hex.
std::string render_flat(const nlohmann::json& object);

}  // namespace rimu::rimuctl
