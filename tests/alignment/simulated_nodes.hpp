#pragma once
// A bus of simulated sensor nodes for the alignment tests: each node samples a known signal on
// its own free-running clock (random offset and sampling phase, drift within +/-100 ppm, a
// slow wander if asked), stamps the 24-bit node time and the 4-bit counter as protocol.md
// says, and its frames reach the host after a random latency (0.1-5 ms, occasionally much
// more), in order per node as a CAN controller delivers them. Every sample carries its truth:
// the host time of its real sampling instant and the true value.

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "drivers/node_sample.hpp"

namespace rimu::test {

struct SimulatedNodeSpec {
  int node = 1;
  std::int64_t clock_at_start_us = 0;  // node clock reading at the bus's host start time
  std::int64_t sampling_phase_us = 0;  // node samples at node times phase + k * period
  double drift_ppm = 0.0;              // the node clock runs fast by this much
  double drift_wander_ppm = 0.0;       // amplitude of a sinusoidal drift change
  double drift_wander_period_s = 300.0;
  double amplitude_mps2 = 1.0;  // signal: bias + amplitude * sin(2 pi f t + phase)
  double frequency_hz = 1.0;
  double phase_rad = 0.0;
  double bias_mps2 = 9.81 * 0.57735;
};

enum class LatencyShape : std::uint8_t {
  kUniform,     // flat over [min, max]: the least informative shape for the clock estimate
  kLogUniform,  // density ~ 1/latency: most frames fast, a tail to max
};

struct LatencyModel {
  LatencyShape shape = LatencyShape::kUniform;
  double min_us = 100.0;
  double max_us = 5000.0;
  double spike_probability = 0.01;  // "occasionally more"
  double spike_max_us = 30'000.0;
};

struct SimulatedSample {
  drivers::NodeSample sample;        // what the host receives
  std::int64_t true_instant_ns = 0;  // host time of the real sampling instant
  std::int64_t node_time_us = 0;     // unwrapped node clock reading (this boot)
  double true_value_mps2 = 0.0;
};

class SimulatedBus {
 public:
  SimulatedBus(const std::vector<SimulatedNodeSpec>& nodes, double sample_rate_hz, LatencyModel latency,
               std::uint64_t seed, std::int64_t host_start_ns);

  // Seven nodes with random offsets (anywhere in the 24-bit range), phases and drifts.
  static std::vector<SimulatedNodeSpec> random_nodes(int count, std::uint64_t seed, double max_drift_ppm = 100.0);

  // The next frame in host receive order.
  SimulatedSample next();

  // The true signal of `node` at host time `host_ns`, and its bounds for the error budget.
  double true_value(int node, std::int64_t host_ns) const;
  double max_abs_derivative(int node) const;         // m/s^2 per s
  double max_abs_second_derivative(int node) const;  // m/s^2 per s^2

  // Scripted events (host time ranges of the sampling instant).
  void lose(int node, std::int64_t from_ns, std::int64_t to_ns);  // counted, never sent
  void delay(int node, std::int64_t from_ns, std::int64_t to_ns, std::int64_t extra_ns);
  void reboot(int node, std::int64_t at_ns, std::int64_t boot_time_ns, std::int64_t new_clock_us);
  void stop(int node, std::int64_t at_ns);
  void mark_invalid(int node, std::int64_t from_ns, std::int64_t to_ns);
  void set_status(int node, std::uint8_t flags, std::int64_t from_ns, std::int64_t to_ns);

  std::int64_t host_start_ns() const { return host_start_ns_; }

 private:
  struct Range {
    int node;
    std::int64_t from_ns, to_ns, extra_ns;
    std::uint8_t flags;
  };
  struct NodeState {
    SimulatedNodeSpec spec;
    double instant_ns = 0.0;        // relative to host start, of the pending sample
    std::int64_t node_time_us = 0;  // of the pending sample
    std::uint8_t counter = 0;
    double last_receive_ns = -1e18;
    bool stopped = false;
    std::int64_t stop_at_ns = 0;
    bool has_stop = false;
    std::optional<SimulatedSample> pending;
  };

  void advance(NodeState& n);  // step the node's clock to its next sampling instant
  void prepare(NodeState& n);  // make n.pending from the node's current instant
  double drift_at(const NodeState& n, double t_ns) const;
  static bool in(const Range& r, int node, std::int64_t t) { return r.node == node && t >= r.from_ns && t < r.to_ns; }

  std::vector<NodeState> nodes_;
  double period_us_;
  LatencyModel latency_;
  std::mt19937_64 rng_;
  std::int64_t host_start_ns_;
  std::vector<Range> lost_, delayed_, invalid_, status_;
  struct Reboot {
    int node;
    std::int64_t at_ns, boot_time_ns, new_clock_us;
    bool done;
  };
  std::vector<Reboot> reboots_;
};

}  // namespace rimu::test
