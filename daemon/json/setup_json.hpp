#pragma once
// The setup check (daemon/pipeline/setup_check.hpp) as JSON: HEALTH's `warnings` and STATS'
// `setup` (schema/health.schema.json, schema/stats.schema.json).

#include <nlohmann/json.hpp>

#include "daemon/pipeline/pipeline.hpp"

namespace rimu::daemon {

// [{"code":..., "message":..., "key":..., "suggestion":..., "nodes":[...], "since":...}, ...];
// always an array, empty when the setup looks right.
nlohmann::json setup_warnings_json(const Pipeline& pipeline);

// {"warnings":[...], "nodes":[{"id", "can_id", "frames", "rate_hz"}...], "unknown_ids":[...],
//  "parity":{"epochs", "median_ratio"}}.
nlohmann::json setup_stats_json(const Pipeline& pipeline);

}  // namespace rimu::daemon
