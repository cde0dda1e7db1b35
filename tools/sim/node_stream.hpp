#pragma once
// One node from sampling instant to received frame: its timebase, its sensor, its path over
// the bus. Yields every sample it takes, delivered or not, so that the expected health sees
// each node's silences as they happen and the merge keeps nodes in step.

#include <cstdint>

#include "drivers/can_frame.hpp"
#include "drivers/node_sample.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "tools/sim/bus_delivery.hpp"
#include "tools/sim/expected_health.hpp"
#include "tools/sim/node_timebase.hpp"
#include "tools/sim/sensor_channel.hpp"

namespace rimu::sim {

struct NodeCounts {
  std::uint64_t samples = 0;       // taken by the node
  std::uint64_t silent = 0;        // not sent: dropout
  std::uint64_t dropped = 0;       // sent, lost on the bus
  std::uint64_t lost_bus_off = 0;  // sent while the host's controller was bus-off
  std::uint64_t delivered = 0;     // frames in the log
  std::uint64_t no_value = 0;      // delivered with INT32_MIN
  std::uint64_t flagged = 0;       // delivered with a status flag
  std::uint64_t reboots = 0;
};

class NodeStream {
 public:
  NodeStream(const NodeParameters& node, const Scenario& scenario, const std::vector<BusOffWindow>* windows,
             const drivers::NodeIdMap* map, std::int64_t start_time_ns, std::uint64_t seed);

  // Takes the next sample and reports it to `expected`; false when the scenario has ended.
  bool advance(ExpectedHealth& expected);

  // The sample taken by the last successful advance().
  bool delivered() const { return delivered_; }
  // The merge key, ns since t = 0: the receive time when delivered; otherwise never before the
  // previous delivered frame, so each node's keys only grow.
  std::int64_t key_ns() const { return key_ns_; }
  const drivers::NodeSample& sample() const { return sample_; }
  const drivers::CanFrame& frame() const { return frame_; }
  double sample_time_s() const { return instant_.time_s; }
  const NodeCounts& counts() const { return counts_; }
  const NodeParameters& parameters() const { return node_; }

 private:
  NodeParameters node_;
  int index_;
  std::int64_t start_time_ns_;
  const drivers::NodeIdMap* map_;
  NodeTimebase timebase_;
  SensorChannel sensor_;
  NodeBusDelivery bus_;
  SampleInstant instant_;
  drivers::NodeSample sample_;
  drivers::CanFrame frame_;
  bool delivered_ = false;
  std::int64_t key_ns_ = 0;
  NodeCounts counts_;
};

}  // namespace rimu::sim
