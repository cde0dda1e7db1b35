// The cross-checks that need every table: each node's CAN identifier, axis and sigma from its
// [[node]] or the defaults, no identifier twice; sources distinct, each node carried by
// exactly one of them.
#include <map>
#include <optional>
#include <string>

#include "daemon/config/config_steps.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "fdi/configuration_error.hpp"

namespace rimu::daemon {
namespace {

// Where a node's CAN identifier comes from, for the message about a clash.
struct IdOrigin {
  std::uint32_t line = 0;
  std::string key;
};

// can.base_id's line, or [can]'s, or 0 when the file has neither.
std::uint32_t base_id_line(const toml::table& root) {
  const toml::table* can = root["can"].as_table();
  if (can == nullptr) return 0;
  const toml::node* n = can->get("base_id");
  return (n != nullptr ? n->source() : can->source()).begin.line;
}

// The cone's axes, or nothing and a problem at geometry.cone_half_angle_deg: the range check
// lets 90 deg through, whose axes all lie in one plane, and Geometry refuses them.
std::optional<fdi::Geometry> cone_of(ProblemList& problems, const toml::table& root, const DaemonConfig& c) {
  try {
    return fdi::Geometry::cone(c.node_count, c.cone_half_angle_deg);
  } catch (const fdi::ConfigurationError& e) {
    const toml::table* geometry = root["geometry"].as_table();
    const toml::node* key = geometry != nullptr ? geometry->get("cone_half_angle_deg") : nullptr;
    problems.add(key != nullptr ? key->source().begin.line : 0, "geometry.cone_half_angle_deg", e.what());
    return std::nullopt;
  }
}

// The node with what its [[node]] says (if anything) over the defaults; can_id 0 when it is
// still to come from the base; no axis without a cone (the cone's problem is reported).
NodeConfig node_with_entry(const DaemonConfig& c, const std::optional<fdi::Geometry>& cone, int k, const NodeEntry* e) {
  NodeConfig n;
  n.id = k;
  n.sigma_mps2 = c.sigma_mps2;
  if (cone) {
    const Eigen::Vector3d a = cone->axis(k - 1);
    n.axis = {a.x(), a.y(), a.z()};
  }
  if (e == nullptr) return n;
  if (e->sigma_mps2) n.sigma_mps2 = *e->sigma_mps2;
  if (e->axis) {
    n.axis = *e->axis;
    n.axis_configured = true;
  }
  if (e->can_id) n.can_id = *e->can_id;
  return n;
}

void claim_can_id(ProblemList& problems, std::map<std::uint32_t, int>& node_by_can_id, const NodeConfig& n,
                  const IdOrigin& origin) {
  if (const auto dup = node_by_can_id.find(n.can_id); dup != node_by_can_id.end()) {
    problems.add(origin.line, origin.key,
                 "node " + std::to_string(n.id) + " and node " + std::to_string(dup->second) + " both use CAN id " +
                     std::to_string(n.can_id));
  } else {
    node_by_can_id.emplace(n.can_id, n.id);
  }
}

bool same_device(const SourceConfig& a, const SourceConfig& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case SourceKind::socketcan: return a.interface == b.interface;
    case SourceKind::slcan: return a.port == b.port;
    case SourceKind::virtual_stream: return a.path == b.path;
  }
  return false;
}

void check_distinct(ProblemList& problems, const std::vector<SourceEntry>& sources) {
  for (std::size_t i = 0; i < sources.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const SourceConfig& a = sources[i].config;
      const SourceConfig& b = sources[j].config;
      if (a.name == b.name) {
        problems.add(
            sources[i].line, indexed("source", i) + ".name",
            "source name '" + a.name + "' is used twice (also at line " + std::to_string(sources[j].line) + ")");
      } else if (same_device(a, b)) {
        problems.add(sources[i].line, indexed("source", i),
                     "reads the same device as source[" + std::to_string(j) + "] (line " +
                         std::to_string(sources[j].line) + ")");
      }
    }
  }
}

// For each node (0-based), the index of the source that carries it, or -1.
std::vector<int> assign_carriers(ProblemList& problems, const DaemonConfig& c, std::vector<SourceEntry>& sources) {
  std::vector<int> carrier(static_cast<std::size_t>(c.node_count), -1);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    SourceEntry& e = sources[i];
    if (!e.has_nodes) {
      if (sources.size() > 1) {
        problems.add(e.line, indexed("source", i) + ".nodes",
                     "missing: with more than one source, each must list the nodes it carries");
        continue;
      }
      e.config.nodes.clear();
      for (int k = 1; k <= c.node_count; ++k) e.config.nodes.push_back(k);
    }
    for (int k : e.config.nodes) {
      int& owner = carrier[static_cast<std::size_t>(k - 1)];
      if (owner >= 0) {
        problems.add(e.nodes_line, indexed("source", i) + ".nodes",
                     "node " + std::to_string(k) + " is already carried by source '" +
                         sources[static_cast<std::size_t>(owner)].config.name + "'");
      } else {
        owner = static_cast<int>(i);
      }
    }
  }
  return carrier;
}

void name_carriers(ProblemList& problems, DaemonConfig& c, const std::vector<SourceEntry>& sources,
                   const std::vector<int>& carrier) {
  std::string uncovered;
  for (int k = 1; k <= c.node_count; ++k) {
    const int owner = carrier[static_cast<std::size_t>(k - 1)];
    if (owner < 0) {
      uncovered += (uncovered.empty() ? "" : ", ") + std::to_string(k);
    } else {
      c.nodes[static_cast<std::size_t>(k - 1)].source = sources[static_cast<std::size_t>(owner)].config.name;
    }
  }
  if (!uncovered.empty()) {
    problems.add(sources.front().line, "source",
                 std::string(uncovered.find(',') == std::string::npos ? "node " : "nodes ") + uncovered +
                     " carried by no source");
  }
}

}  // namespace

void resolve_nodes(ProblemList& problems, const toml::table& root, DaemonConfig& c, const NodeEntries& entries) {
  const std::optional<fdi::Geometry> cone = cone_of(problems, root, c);
  const std::uint32_t base_line = base_id_line(root);
  bool base_reported = false;
  std::map<std::uint32_t, int> node_by_can_id;
  c.nodes.clear();
  for (int k = 1; k <= c.node_count; ++k) {
    const auto it = entries.find(k);
    const NodeEntry* entry = it == entries.end() ? nullptr : &it->second;
    NodeConfig n = node_with_entry(c, cone, k, entry);
    IdOrigin origin{base_line, "can.base_id"};
    if (entry != nullptr && entry->can_id) {
      origin = {entry->can_id_line, entry->prefix + ".can_id"};
    } else if (c.can_base_id + static_cast<std::uint32_t>(k) > drivers::NodeIdMap::kMaxStandardId) {
      if (!base_reported) {
        problems.add(base_line, "can.base_id",
                     "base " + std::to_string(c.can_base_id) + " + node " + std::to_string(k) +
                         " is past the 11-bit range (0x7FF)");
        base_reported = true;
      }
      continue;
    } else {
      n.can_id = c.can_base_id + static_cast<std::uint32_t>(k);
    }
    claim_can_id(problems, node_by_can_id, n, origin);
    c.nodes.push_back(n);
  }
}

void resolve_sources(ProblemList& problems, DaemonConfig& c, std::vector<SourceEntry>& sources) {
  if (sources.empty()) {
    SourceEntry e;
    e.config.name = kDefaultSourceName;
    e.config.interface = kDefaultSourceName;
    sources.push_back(e);
  }
  check_distinct(problems, sources);
  const std::vector<int> carrier = assign_carriers(problems, c, sources);
  if (!problems.failed()) name_carriers(problems, c, sources, carrier);
  c.sources.clear();
  for (SourceEntry& e : sources) c.sources.push_back(std::move(e.config));
}

}  // namespace rimu::daemon
