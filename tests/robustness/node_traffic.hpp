#pragma once
// Sample frames from seven (or n) sensor nodes on the cone, as protocol.md has them send:
// each node on its own free-running clock (offset, drift), its counter, its CAN ID; the
// host receives each frame a fixed latency after the node sampled it. For the robustness
// tests that drive the daemon's Pipeline with what a bus does.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "drivers/can_frame.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "fdi/geometry.hpp"

namespace rimu::robustness {

inline constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;

class NodeTraffic {
 public:
  struct Node {
    double drift_ppm = 0.0;        // the node clock runs fast by this much
    double clock_offset_us = 0.0;  // node time at host kStart_ns
    std::uint8_t counter = 0;
    bool silent = false;
  };

  NodeTraffic(int node_count, double rate_hz)
      : geometry_(fdi::Geometry::cone(node_count)),
        map_(drivers::NodeIdMap::kDefaultBase, node_count),
        period_ns_(std::llround(1e9 / rate_hz)),
        nodes_(static_cast<std::size_t>(node_count)) {
    for (std::size_t k = 0; k < nodes_.size(); ++k)
      nodes_[k].clock_offset_us = 1'234'567.0 * static_cast<double>(k + 1);
  }

  Node& node(int k) { return nodes_[static_cast<std::size_t>(k - 1)]; }
  const fdi::Geometry& geometry() const { return geometry_; }

  // One sample from every node that is not silent, sampled at `round` periods after the
  // start, each received 0.3 ms + 0.1 ms per node later. The value is the node's axis times
  // a steady specific force plus a deterministic ripple (live noise never repeats).
  std::vector<drivers::ReceivedFrame> round(std::int64_t round) {
    std::vector<drivers::ReceivedFrame> out;
    const std::int64_t sampled_ns = kStart_ns + round * period_ns_;
    const Eigen::Vector3d f(0.2, -0.1, -9.80665);
    for (int k = 1; k <= static_cast<int>(nodes_.size()); ++k) {
      Node& n = node(k);
      n.counter = static_cast<std::uint8_t>((n.counter + 1) & 0x0F);
      if (n.silent) continue;
      drivers::NodeSample s;
      s.node = k;
      const double elapsed_us = static_cast<double>(sampled_ns - kStart_ns) * 1e-3;
      const double node_us = n.clock_offset_us + elapsed_us * (1.0 + n.drift_ppm * 1e-6);
      s.node_time_us = static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(node_us)) & 0xFFFFFFU);
      s.counter = n.counter;
      s.has_value = true;
      s.specific_force_mps2 = geometry_.axis(k - 1).dot(f) + 0.002 * std::sin(0.37 * static_cast<double>(round) + k);
      drivers::ReceivedFrame r;
      r.frame = drivers::encode_sample(s, map_);
      r.host_time_ns = sampled_ns + 300'000 + std::int64_t{100'000} * k;
      out.push_back(r);
    }
    return out;
  }

  std::int64_t period_ns() const { return period_ns_; }

 private:
  fdi::Geometry geometry_;
  drivers::NodeIdMap map_;
  std::int64_t period_ns_;
  std::vector<Node> nodes_;
};

}  // namespace rimu::robustness
