#include "tools/sim/node_parameters.hpp"

#include "drivers/transport/node_id_map.hpp"
#include "tools/sim/random_stream.hpp"

namespace rimu::sim {
namespace {

constexpr double kNodeClockModulus_us = 16'777'216.0;

}  // namespace

std::vector<NodeParameters> resolve_node_parameters(const Scenario& scenario, std::uint64_t seed) {
  const drivers::NodeIdMap map(scenario.can_id_base, scenario.node_count);
  const double period_us = 1e6 / scenario.rate_hz;
  std::vector<NodeParameters> out;
  for (int k = 1; k <= scenario.node_count; ++k) {
    const auto i = static_cast<std::size_t>(k - 1);
    const NodeClockSpec& c = scenario.clocks[i];
    // Every draw is made whether or not the scenario fixes the value, so fixing one value
    // of one node changes nothing else.
    RandomStream rng(seed, RandomPurpose::node_clock, static_cast<std::uint64_t>(k));
    const double offset = rng.uniform(0.0, kNodeClockModulus_us);
    const double drift = rng.uniform(-scenario.drift_limit_ppm, scenario.drift_limit_ppm);
    const double phase = rng.uniform(0.0, period_us);
    const auto counter = static_cast<int>(rng.below(16));
    const double reboot_clock = rng.uniform(0.0, kDefaultRebootClockMax_us);
    const double reboot_phase = rng.uniform(0.0, period_us);

    NodeParameters p;
    p.node = k;
    p.can_id = map.id_of(k);
    p.axis = scenario.axes[i];
    p.offset_us = c.offset_us.value_or(offset);
    p.drift_ppm = c.drift_ppm.value_or(drift);
    p.phase_us = c.phase_us.value_or(phase);
    p.counter_start = c.counter_start.value_or(counter);
    p.reboots = c.reboot_at_s.has_value();
    p.reboot_at_s = c.reboot_at_s.value_or(0.0);
    p.reboot_gap_s = c.reboot_gap_s;
    p.reboot_counter = c.reboot_counter;
    p.reboot_clock_us = c.reboot_clock_us.value_or(reboot_clock);
    p.reboot_phase_us = reboot_phase;
    p.sensor = scenario.sensors[i];
    out.push_back(p);
  }
  return out;
}

}  // namespace rimu::sim
