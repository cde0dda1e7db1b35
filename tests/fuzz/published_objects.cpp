#include "tests/fuzz/published_objects.hpp"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/json/health_json.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace rimu::fuzz {
namespace {

void check_finite(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    RIMU_FUZZ_CHECK(std::isfinite(j.get<double>()), "%s is %g", path.c_str(), j.get<double>());
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items()) check_finite(value, path + "." + key);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) check_finite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

void check_published_objects(const daemon::Pipeline& pipeline) {
  const nlohmann::json health = daemon::health_object(pipeline);
  RIMU_FUZZ_CHECK(health.value("class", "") == "HEALTH", "HEALTH object without its class");
  check_finite(health, "HEALTH");
  (void)health.dump();
  const nlohmann::json stats = daemon::stats_object(pipeline);
  RIMU_FUZZ_CHECK(stats.value("class", "") == "STATS", "STATS object without its class");
  check_finite(stats, "STATS");
  (void)stats.dump();
}

}  // namespace rimu::fuzz
