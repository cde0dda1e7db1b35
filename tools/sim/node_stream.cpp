#include "tools/sim/node_stream.hpp"

#include <algorithm>

#include "drivers/transport/sample_codec.hpp"

namespace rimu::sim {

NodeStream::NodeStream(const NodeParameters& node, const Scenario& scenario, const std::vector<BusOffWindow>* windows,
                       const drivers::NodeIdMap* map, std::int64_t start_time_ns, std::uint64_t seed)
    : node_(node),
      index_(node.node - 1),
      start_time_ns_(start_time_ns),
      map_(map),
      timebase_(node, scenario.rate_hz, scenario.duration_s),
      sensor_(node, scenario.motion, NodeFaults(scenario.faults, node.node), seed),
      bus_(scenario.bus, windows, seed, node.node) {}

bool NodeStream::advance(ExpectedHealth& expected) {
  if (!timebase_.next(instant_)) return false;
  ++counts_.samples;
  if (instant_.first_after_reboot) ++counts_.reboots;
  const SensorReading r = sensor_.read(instant_.time_s);

  SampleObservation o;
  o.time_s = instant_.time_s;
  o.transmitted = r.transmitted;
  o.has_value = r.has_value;
  o.status = r.status;
  o.raw = r.raw;
  o.deviation_sigmas = r.deviation_sigmas;

  delivered_ = false;
  std::int64_t receive_ns = 0;
  if (!r.transmitted) {
    ++counts_.silent;
  } else {
    switch (bus_.deliver(instant_.time_s, receive_ns)) {
      case NodeBusDelivery::Outcome::delivered: delivered_ = true; break;
      case NodeBusDelivery::Outcome::dropped: ++counts_.dropped; break;
      case NodeBusDelivery::Outcome::bus_off: ++counts_.lost_bus_off; break;
    }
  }
  if (delivered_) {
    ++counts_.delivered;
    if (!r.has_value) ++counts_.no_value;
    if (r.status != 0) ++counts_.flagged;
    sample_.node = node_.node;
    sample_.host_time_ns = start_time_ns_ + receive_ns;
    sample_.node_time_us = instant_.node_time_us;
    sample_.counter = instant_.counter;
    sample_.status = r.status;
    sample_.has_value = r.has_value;
    sample_.specific_force_mps2 = r.has_value ? static_cast<double>(r.raw) * drivers::kSampleLsb_mps2 : 0.0;
    frame_ = drivers::encode_sample(sample_, *map_);
    o.delivered = true;
    o.receive_ns = receive_ns;
    key_ns_ = receive_ns;
  } else {
    key_ns_ = std::max(to_ns(instant_.time_s), bus_.last_receive_ns());
  }
  expected.observe(index_, o);
  return true;
}

}  // namespace rimu::sim
