#include "daemon/json/setup_json.hpp"

#include <algorithm>
#include <cstdio>

#include "replay/iso_time.hpp"

namespace rimu::daemon {
namespace {

using nlohmann::json;

// STATS lists the busiest foreign identifiers, not all 2048 a noisy bus may use.
constexpr std::size_t kMaxUnknownIdsListed = 32;

std::string hex_id(std::uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%03X", static_cast<unsigned>(id));
  return buf;
}

json text_or_null(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

json rate_or_null(const SetupCheck& c, std::uint32_t id) {
  const std::optional<double> r = c.measured_rate_hz(id);
  return r ? json(*r) : json(nullptr);
}

}  // namespace

json setup_warnings_json(const Pipeline& p) {
  json out = json::array();
  for (const SetupWarning& w : p.setup().warnings()) {
    out.push_back(
        json{{"code", to_string(w.code)},
             {"message", w.message},
             {"key", text_or_null(w.key)},
             {"suggestion", text_or_null(w.suggestion)},
             {"nodes", w.nodes},
             {"since", w.since_ns == 0 ? json(nullptr) : json(replay::iso_time_string(p.wall_time_ns(w.since_ns)))}});
  }
  return out;
}

json setup_stats_json(const Pipeline& p) {
  const SetupCheck& c = p.setup();
  json nodes = json::array();
  for (const NodeConfig& n : p.config().nodes) {
    nodes.push_back(json{{"id", n.id},
                         {"can_id", hex_id(n.can_id)},
                         {"frames", c.traffic(n.can_id).frames},
                         {"rate_hz", rate_or_null(c, n.can_id)}});
  }
  std::vector<std::uint32_t> unknown;
  for (std::uint32_t id = 0; id <= drivers::NodeIdMap::kMaxStandardId; ++id) {
    if (!c.is_configured(id) && c.traffic(id).frames != 0) unknown.push_back(id);
  }
  std::stable_sort(unknown.begin(), unknown.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return c.traffic(a).frames > c.traffic(b).frames; });
  if (unknown.size() > kMaxUnknownIdsListed) unknown.resize(kMaxUnknownIdsListed);
  json ids = json::array();
  for (std::uint32_t id : unknown) {
    ids.push_back(json{{"can_id", hex_id(id)},
                       {"frames", c.traffic(id).frames},
                       {"looks_like_node", c.looks_like_node(id)},
                       {"rate_hz", rate_or_null(c, id)}});
  }
  const std::optional<double> ratio = c.parity_median_ratio();
  return json{{"warnings", setup_warnings_json(p)},
              {"nodes", std::move(nodes)},
              {"unknown_ids", std::move(ids)},
              {"parity", {{"epochs", c.parity_epochs()}, {"median_ratio", ratio ? json(*ratio) : json(nullptr)}}}};
}

}  // namespace rimu::daemon
