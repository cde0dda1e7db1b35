#pragma once
// A whole scenario as the host receives it: the nodes, the bus events and the unrelated
// traffic, merged into receive-time order. Pull one frame at a time; memory stays constant
// however long the scenario (one pending item per source, a heap over the sources).

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/can_frame.hpp"
#include "drivers/node_sample.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "tools/sim/bus_traffic.hpp"
#include "tools/sim/expected_health.hpp"
#include "tools/sim/node_parameters.hpp"
#include "tools/sim/node_stream.hpp"
#include "tools/sim/scenario.hpp"

namespace rimu::sim {

enum class FrameOrigin : std::uint8_t { sample, bus_event, background };

struct SimulatedFrame {
  drivers::ReceivedFrame received;  // host_time_ns is CLOCK_REALTIME (start_time_s + t)
  FrameOrigin origin = FrameOrigin::sample;
  drivers::NodeSample sample;                            // sample frames: what the node encoded
  double sample_time_s = 0.0;                            // sample frames: true sampling instant since t = 0
  BusEventKind bus_event = BusEventKind::error_warning;  // bus_event frames
  BackgroundKind background = BackgroundKind::standard;  // background frames
};

struct SimulationCounts {
  std::uint64_t frames = 0;  // delivered, all kinds: the log's lines
  std::uint64_t sample_frames = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t background_frames = 0;
  std::array<std::uint64_t, kBackgroundKindCount> background_by_kind{};
  std::uint64_t background_lost_bus_off = 0;
  std::int64_t first_time_ns = 0;  // host times of the first and last frame (0 when none)
  std::int64_t last_time_ns = 0;
};

class Simulation {
 public:
  // The scenario is copied; nothing is drawn until the first next().
  Simulation(const Scenario& scenario, std::uint64_t seed);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // The next frame in receive-time order; false at the end, after which expected() is final.
  bool next(SimulatedFrame& out);

  const Scenario& scenario() const;
  std::uint64_t seed() const;
  std::int64_t start_time_ns() const;
  const std::vector<NodeParameters>& nodes() const;
  const NodeCounts& node_counts(int node_index) const;
  const SimulationCounts& counts() const;
  const ExpectedHealth& expected() const;
  const std::vector<TimedBusEvent>& bus_events() const;
  bool finished() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Runs a scenario to its end and returns nothing but the counts: for tests and benchmarks
// that want the truth without the frames.
SimulationCounts run_to_end(Simulation& simulation);

}  // namespace rimu::sim
