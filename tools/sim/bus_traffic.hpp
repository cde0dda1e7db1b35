#pragma once
// The frames on the bus that are not samples: error frames at the scenario's bus events, and
// unrelated traffic (other identifiers, extended, RTR, CAN FD, a node's identifier with the
// wrong DLC), each kind a Poisson stream.

#include <cstdint>
#include <string_view>
#include <vector>

#include "drivers/can_frame.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "tools/sim/bus_delivery.hpp"
#include "tools/sim/random_stream.hpp"
#include "tools/sim/scenario.hpp"

namespace rimu::sim {

// The error frame (CAN_ERR_FLAG, linux/can/error.h classes) a SocketCAN controller reports.
drivers::CanFrame bus_event_frame(BusEventKind kind);

struct TimedBusEvent {
  std::int64_t time_ns = 0;  // since t = 0
  BusEventKind kind = BusEventKind::error_warning;
};
// The scenario's events in time order, with the "restarted" that ends each bus-off that has
// an off_for_s inside the scenario.
std::vector<TimedBusEvent> bus_event_timeline(const BusSpec& bus, double duration_s);

enum class BackgroundKind : std::uint8_t { standard, extended, remote, fd, wrong_length };
inline constexpr int kBackgroundKindCount = 5;
std::string_view to_string(BackgroundKind kind);
double rate_hz(const BackgroundTrafficSpec& spec, BackgroundKind kind);

class BackgroundStream {
 public:
  BackgroundStream(BackgroundKind kind, double rate_hz, double duration_s, const drivers::NodeIdMap& map,
                   std::uint64_t seed, const std::vector<BusOffWindow>* windows);

  // The next frame before the end of the scenario; false when there is none. `lost` is set
  // for frames that arrived while the controller was bus-off (not received).
  bool next(std::int64_t& time_ns, drivers::CanFrame& frame, bool& lost);

 private:
  drivers::CanFrame make_frame();

  BackgroundKind kind_;
  double mean_gap_s_;
  double duration_s_;
  const drivers::NodeIdMap* map_;
  RandomStream rng_;
  const std::vector<BusOffWindow>* windows_;
  double time_s_ = 0.0;
};

}  // namespace rimu::sim
