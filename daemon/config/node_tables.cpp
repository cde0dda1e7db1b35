// [[node]]: what the file says of each node (its CAN identifier, axis and sigma), checked
// one table at a time; config_resolve.cpp puts them together with the defaults.
#include <algorithm>
#include <cmath>
#include <string>

#include "daemon/config/config_steps.hpp"
#include "drivers/transport/node_id_map.hpp"

namespace rimu::daemon {
namespace {

void read_axis(const StrictTable& t, NodeEntry& e) {
  const toml::node* n = t.get("axis");
  if (n == nullptr) return;
  const auto* a = n->as_array();
  if (a == nullptr || a->size() != 3 ||
      !std::all_of(a->begin(), a->end(), [](const toml::node& x) { return x.is_number(); })) {
    t.complain_about(*n, "axis", "expected an array of three numbers [x, y, z]");
    return;
  }
  std::array<double, 3> axis{};
  for (std::size_t j = 0; j < 3; ++j) axis[j] = a->get(j)->value<double>().value_or(0.0);
  const double norm = std::hypot(axis[0], axis[1], axis[2]);
  if (!std::isfinite(norm) || norm < 1e-9) {
    t.complain_about(*n, "axis", "is not a usable direction (zero or non-finite)");
    return;
  }
  // Printed effective configurations hold unit axes already; dividing again would move them
  // by an ulp and make the printed file run differently from the original.
  if (std::abs(norm - 1.0) > 1e-12) {
    for (double& x : axis) x /= norm;
  }
  e.axis = axis;
  e.axis_line = n->source().begin.line;
}

// The node's number, checked; nullopt when missing, out of range or a duplicate (a problem).
std::optional<int> read_node_id(const StrictTable& t, const DaemonConfig& c, const NodeEntries& seen) {
  const toml::node* id_node = t.get("id");
  if (id_node == nullptr) {
    t.complain_at(t.line(), "id", "missing: every [[node]] needs its node number");
    return std::nullopt;
  }
  const std::optional<std::int64_t> id = t.integer("id", 1, c.node_count);
  if (!id) return std::nullopt;
  const int k = static_cast<int>(*id);
  if (const auto it = seen.find(k); it != seen.end()) {
    t.complain_about(*id_node, "id",
                     "duplicate node " + std::to_string(k) + " (already configured at line " +
                         std::to_string(it->second.line) + ")");
    return std::nullopt;
  }
  return k;
}

}  // namespace

NodeEntries read_nodes(const StrictTable& root, const DaemonConfig& c) {
  NodeEntries entries;
  for (const StrictTable& t : child_tables(root, "node")) {
    t.allow_only({"id", "can_id", "axis", "sigma_mps2"});
    const std::optional<int> k = read_node_id(t, c, entries);
    if (!k) continue;
    NodeEntry e;
    e.prefix = t.name();
    e.line = t.line();
    if (const std::optional<std::int64_t> id = t.integer("can_id", 0, drivers::NodeIdMap::kMaxStandardId)) {
      e.can_id = static_cast<std::uint32_t>(*id);
      e.can_id_line = t.line_of("can_id");
    }
    read_axis(t, e);
    e.sigma_mps2 = t.number("sigma_mps2", above(0.0, 1000.0));
    entries.emplace(*k, e);
  }
  return entries;
}

}  // namespace rimu::daemon
