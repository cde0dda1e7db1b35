#pragma once
// The configuration loader's steps, in the order config_loader.cpp runs them: the settings
// tables, the [[node]] and [[source]] tables, then the cross-checks that need all of them
// (resolving nodes and sources), then what the layers themselves would refuse. Each step adds
// its problems to the ProblemList behind the tables it reads.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "daemon/config/config_reading.hpp"
#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

// One [[node]] table as the file gives it, before defaults.
struct NodeEntry {
  std::string prefix;  // "node[2]"
  std::uint32_t line = 0;
  std::optional<std::uint32_t> can_id;
  std::uint32_t can_id_line = 0;
  std::optional<std::array<double, 3>> axis;  // unit length
  std::uint32_t axis_line = 0;
  std::optional<double> sigma_mps2;
};
using NodeEntries = std::map<int, NodeEntry>;  // by node number

// One [[source]] table, its kind's keys checked; `config.nodes` sorted.
struct SourceEntry {
  std::uint32_t line = 0;
  std::uint32_t nodes_line = 0;
  bool has_nodes = false;
  SourceConfig config;
};

// [imu], [alignment], [can], [geometry], [noise], [fdi] (settings_tables.cpp).
void read_measurement_settings(const StrictTable& root, DaemonConfig& c);
// [socket], [recorder], [daemon] (service_tables.cpp).
void read_service_settings(const StrictTable& root, DaemonConfig& c);
// [[node]] (node_tables.cpp); needs c.node_count.
NodeEntries read_nodes(const StrictTable& root, const DaemonConfig& c);
// [[source]] (source_tables.cpp); needs c.node_count.
std::vector<SourceEntry> read_sources(const StrictTable& root, const DaemonConfig& c);

// c.nodes: each node's CAN identifier, axis and sigma, from [[node]] or the defaults; CAN
// identifiers unique (config_resolve.cpp).
void resolve_nodes(ProblemList& problems, const toml::table& root, DaemonConfig& c, const NodeEntries& entries);
// c.sources and each node's source: distinct sources, every node carried by exactly one
// (config_resolve.cpp).
void resolve_sources(ProblemList& problems, DaemonConfig& c, std::vector<SourceEntry>& sources);

// The FDI geometry's own refusal and check_layers' problems, each at the key (and line) of
// the file that caused it (layer_problem_keys.cpp).
void report_layer_problems(ProblemList& problems, const toml::table& root, const DaemonConfig& c,
                           const NodeEntries& entries);

}  // namespace rimu::daemon
