#include "tools/sim/bus_delivery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rimu::sim {

std::vector<BusOffWindow> bus_off_windows(const BusSpec& bus) {
  std::vector<BusOffWindow> w;
  for (const BusEventSpec& e : bus.events) {
    if (e.kind != BusEventKind::bus_off) continue;
    w.push_back({to_ns(e.at_s), e.off_for_s ? to_ns(e.at_s + *e.off_for_s) : std::numeric_limits<std::int64_t>::max()});
  }
  std::sort(w.begin(), w.end(), [](const BusOffWindow& a, const BusOffWindow& b) { return a.begin_ns < b.begin_ns; });
  return w;
}

bool in_bus_off(const std::vector<BusOffWindow>& windows, std::int64_t t_ns) {
  for (const BusOffWindow& w : windows) {
    if (t_ns >= w.begin_ns && t_ns < w.end_ns) return true;
  }
  return false;
}

NodeBusDelivery::NodeBusDelivery(const BusSpec& bus, const std::vector<BusOffWindow>* windows, std::uint64_t seed,
                                 int node)
    : latency_(bus.latency),
      drop_rate_(bus.drop_rate),
      windows_(windows),
      rng_(seed, RandomPurpose::node_bus, static_cast<std::uint64_t>(node)) {}

NodeBusDelivery::Outcome NodeBusDelivery::deliver(double send_time_s, std::int64_t& receive_ns) {
  if (drop_rate_ > 0.0 && rng_.uniform() < drop_rate_) return Outcome::dropped;
  double latency_ms = rng_.uniform(latency_.min_ms, latency_.max_ms);
  if (latency_.tail_probability > 0.0 && rng_.uniform() < latency_.tail_probability) {
    latency_ms = rng_.uniform(latency_.max_ms, latency_.tail_max_ms);
  }
  // A frame waits behind the node's previous one: one transmit queue, one bus.
  const std::int64_t t = std::max(to_ns(send_time_s + latency_ms * 1e-3), last_receive_ns_);
  if (!windows_->empty() && in_bus_off(*windows_, t)) return Outcome::bus_off;
  last_receive_ns_ = t;
  receive_ns = t;
  return Outcome::delivered;
}

}  // namespace rimu::sim
