#pragma once
// How one node's frames reach the host: a delay from the sampling instant (uniform, with an
// optional tail of larger delays), frames of one node never overtaking each other (one
// transmit queue, one bus), random loss, and loss while the controller is bus-off.

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "tools/sim/random_stream.hpp"
#include "tools/sim/scenario.hpp"

namespace rimu::sim {

// Receive times at which the controller is off the bus, [begin, end) ns since t = 0.
struct BusOffWindow {
  std::int64_t begin_ns = 0;
  std::int64_t end_ns = 0;
};
std::vector<BusOffWindow> bus_off_windows(const BusSpec& bus);
bool in_bus_off(const std::vector<BusOffWindow>& windows, std::int64_t t_ns);

inline std::int64_t to_ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

class NodeBusDelivery {
 public:
  NodeBusDelivery(const BusSpec& bus, const std::vector<BusOffWindow>* windows, std::uint64_t seed, int node);

  enum class Outcome : std::uint8_t { delivered, dropped, bus_off };
  // The receive time, ns since t = 0, of a frame sent at send_time_s; or why it was lost.
  Outcome deliver(double send_time_s, std::int64_t& receive_ns);

  std::int64_t last_receive_ns() const { return last_receive_ns_; }

 private:
  LatencySpec latency_;
  double drop_rate_;
  const std::vector<BusOffWindow>* windows_;
  RandomStream rng_;
  std::int64_t last_receive_ns_ = 0;
};

}  // namespace rimu::sim
