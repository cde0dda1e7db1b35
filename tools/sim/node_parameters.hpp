#pragma once
// Every per-node number the simulation runs on, with what the scenario left to chance drawn
// from the seed. Written to the truth file, so a replay can be checked against the clock
// parameters the nodes really had.

#include <array>
#include <cstdint>
#include <vector>

#include "tools/sim/scenario.hpp"

namespace rimu::sim {

struct NodeParameters {
  int node = 0;  // 1-based
  std::uint32_t can_id = 0;
  std::array<double, 3> axis{};
  double offset_us = 0.0;  // node clock at t = 0, before the 24-bit wrap
  double drift_ppm = 0.0;  // the node clock runs (1 + drift_ppm 1e-6) times as fast as true time
  double phase_us = 0.0;   // first sample this long (node clock) after t = 0
  int counter_start = 0;   // rolling counter of the first sample
  bool reboots = false;
  double reboot_at_s = 0.0;
  double reboot_gap_s = 0.0;
  CounterAfterReboot reboot_counter = CounterAfterReboot::continues;
  double reboot_clock_us = 0.0;  // node clock when it comes back
  double reboot_phase_us = 0.0;  // first sample after the reboot, this long after it comes back
  SensorSpec sensor;
};

std::vector<NodeParameters> resolve_node_parameters(const Scenario& scenario, std::uint64_t seed);

}  // namespace rimu::sim
