#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

const char* to_string(SourceKind kind) {
  switch (kind) {
    case SourceKind::socketcan: return "socketcan";
    case SourceKind::slcan: return "slcan";
    case SourceKind::virtual_stream: return "virtual";
  }
  return "unknown";
}

drivers::alignment::AlignerConfig DaemonConfig::aligner_config() const {
  drivers::alignment::AlignerConfig a;
  a.node_count = node_count;
  a.sample_rate_hz = sample_rate_hz;
  a.epoch_rate_hz = epoch_rate_hz;
  a.latency_budget_ns = latency_budget_us * 1000;
  a.stale_after_periods = stale_after_periods;
  // The alignment uncertainty takes each node's own noise out of its slope and curvature.
  for (const NodeConfig& n : nodes) {
    if (n.id >= 1 && n.id <= static_cast<int>(a.node_sigma_mps2.size()))
      a.node_sigma_mps2[static_cast<std::size_t>(n.id - 1)] = n.sigma_mps2;
  }
  return a;
}

drivers::NodeIdMap DaemonConfig::node_id_map() const {
  std::vector<drivers::NodeIdOverride> overrides;
  for (const NodeConfig& n : nodes) {
    if (n.can_id != can_base_id + static_cast<std::uint32_t>(n.id)) overrides.push_back({n.id, n.can_id});
  }
  return drivers::NodeIdMap(can_base_id, node_count, overrides);
}

fdi::Geometry DaemonConfig::geometry() const {
  std::vector<std::array<double, 3>> axes;
  axes.reserve(nodes.size());
  for (const NodeConfig& n : nodes) axes.push_back(n.axis);
  return fdi::Geometry::from_axes(axes);
}

fdi::NoiseModel DaemonConfig::noise_model() const {
  std::vector<double> sigmas;
  sigmas.reserve(nodes.size());
  for (const NodeConfig& n : nodes) sigmas.push_back(n.sigma_mps2);
  return fdi::NoiseModel(sigmas);
}

std::vector<std::string> DaemonConfig::source_of_node() const {
  std::vector<std::string> names;
  names.reserve(nodes.size());
  for (const NodeConfig& n : nodes) names.push_back(n.source);
  return names;
}

std::vector<std::string> DaemonConfig::source_names() const {
  std::vector<std::string> names;
  names.reserve(sources.size());
  for (const SourceConfig& s : sources) names.push_back(s.name);
  return names;
}

}  // namespace rimu::daemon
