#include "tests/alignment/simulated_nodes.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rimu::test {

SimulatedBus::SimulatedBus(const std::vector<SimulatedNodeSpec>& nodes, double sample_rate_hz, LatencyModel latency,
                           std::uint64_t seed, std::int64_t host_start_ns)
    : period_us_(std::round(1e6 / sample_rate_hz)), latency_(latency), rng_(seed), host_start_ns_(host_start_ns) {
  const auto period = static_cast<std::int64_t>(period_us_);
  for (const SimulatedNodeSpec& spec : nodes) {
    NodeState n;
    n.spec = spec;
    const std::int64_t since_phase = spec.clock_at_start_us - spec.sampling_phase_us;
    const std::int64_t k = since_phase <= 0 ? 0 : (since_phase + period - 1) / period;
    n.node_time_us = spec.sampling_phase_us + k * period;
    n.instant_ns =
        static_cast<double>(n.node_time_us - spec.clock_at_start_us) * 1000.0 / (1.0 + spec.drift_ppm * 1e-6);
    n.counter = static_cast<std::uint8_t>(rng_() & 0x0F);
    nodes_.push_back(n);
  }
  for (NodeState& n : nodes_) prepare(n);
}

std::vector<SimulatedNodeSpec> SimulatedBus::random_nodes(int count, std::uint64_t seed, double max_drift_ppm) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int64_t> clock(0, (std::int64_t{1} << 24) - 1);
  std::uniform_real_distribution<double> drift(-max_drift_ppm, max_drift_ppm);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SimulatedNodeSpec> specs;
  for (int k = 1; k <= count; ++k) {
    SimulatedNodeSpec s;
    s.node = k;
    s.clock_at_start_us = clock(rng);
    s.sampling_phase_us = 0;
    s.drift_ppm = drift(rng);
    s.amplitude_mps2 = 0.5 + unit(rng);
    s.frequency_hz = 0.5 + 1.5 * unit(rng);
    s.phase_rad = 2.0 * std::numbers::pi * unit(rng);
    specs.push_back(s);
  }
  return specs;
}

double SimulatedBus::drift_at(const NodeState& n, double t_ns) const {
  return n.spec.drift_ppm +
         n.spec.drift_wander_ppm * std::sin(2.0 * std::numbers::pi * t_ns * 1e-9 / n.spec.drift_wander_period_s);
}

void SimulatedBus::advance(NodeState& n) {
  n.node_time_us += static_cast<std::int64_t>(period_us_);
  n.instant_ns += period_us_ * 1000.0 / (1.0 + drift_at(n, n.instant_ns) * 1e-6);
  n.counter = static_cast<std::uint8_t>((n.counter + 1) & 0x0F);
  for (Reboot& r : reboots_) {
    if (!r.done && r.node == n.spec.node && host_start_ns_ + static_cast<std::int64_t>(n.instant_ns) >= r.at_ns) {
      // The documented signature: the timestamp jumps back, the counter carries on.
      r.done = true;
      n.instant_ns += static_cast<double>(r.boot_time_ns);
      n.node_time_us = r.new_clock_us;
    }
  }
  if (n.has_stop && host_start_ns_ + static_cast<std::int64_t>(n.instant_ns) >= n.stop_at_ns) {
    n.stopped = true;
  }
}

void SimulatedBus::prepare(NodeState& n) {
  n.pending.reset();
  while (!n.stopped) {
    const std::int64_t instant = host_start_ns_ + std::llround(n.instant_ns);
    bool lost = false;
    for (const Range& r : lost_) lost = lost || in(r, n.spec.node, instant);
    if (lost) {
      advance(n);
      continue;
    }
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double u = unit(rng_);
    double latency_ns = 1000.0 * (latency_.shape == LatencyShape::kUniform
                                      ? latency_.min_us + u * (latency_.max_us - latency_.min_us)
                                      : latency_.min_us * std::pow(latency_.max_us / latency_.min_us, u));
    if (unit(rng_) < latency_.spike_probability) latency_ns += unit(rng_) * latency_.spike_max_us * 1000.0;
    for (const Range& r : delayed_) {
      if (in(r, n.spec.node, instant)) latency_ns += static_cast<double>(r.extra_ns);
    }
    // A node's frames leave its controller and reach the host in order.
    const double receive_ns = std::max(n.instant_ns + latency_ns, n.last_receive_ns + 1000.0);
    n.last_receive_ns = receive_ns;

    SimulatedSample s;
    s.true_instant_ns = instant;
    s.node_time_us = n.node_time_us;
    s.true_value_mps2 = true_value(n.spec.node, instant);
    s.sample.node = n.spec.node;
    s.sample.host_time_ns = host_start_ns_ + std::llround(receive_ns);
    s.sample.node_time_us = static_cast<std::uint32_t>(n.node_time_us & 0xFFFFFF);
    s.sample.counter = n.counter;
    bool invalid = false;
    for (const Range& r : invalid_) invalid = invalid || in(r, n.spec.node, instant);
    for (const Range& r : status_) {
      if (in(r, n.spec.node, instant)) s.sample.status = static_cast<std::uint8_t>(s.sample.status | r.flags);
    }
    s.sample.has_value = !invalid;
    // The wire carries 1e-6 m/s^2 steps (protocol.md, bytes 0-3).
    s.sample.specific_force_mps2 = invalid ? 0.0 : std::round(s.true_value_mps2 * 1e6) * 1e-6;
    n.pending = s;
    return;
  }
}

SimulatedSample SimulatedBus::next() {
  NodeState* earliest = nullptr;
  for (NodeState& n : nodes_) {
    if (n.pending && (earliest == nullptr || n.pending->sample.host_time_ns < earliest->pending->sample.host_time_ns)) {
      earliest = &n;
    }
  }
  if (earliest == nullptr) throw std::runtime_error("SimulatedBus: every node has stopped");
  SimulatedSample s = *earliest->pending;
  advance(*earliest);
  prepare(*earliest);
  return s;
}

double SimulatedBus::true_value(int node, std::int64_t host_ns) const {
  for (const NodeState& n : nodes_) {
    if (n.spec.node != node) continue;
    const double t_s = static_cast<double>(host_ns - host_start_ns_) * 1e-9;
    return n.spec.bias_mps2 +
           n.spec.amplitude_mps2 * std::sin(2.0 * std::numbers::pi * n.spec.frequency_hz * t_s + n.spec.phase_rad);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double SimulatedBus::max_abs_derivative(int node) const {
  for (const NodeState& n : nodes_) {
    if (n.spec.node == node) return n.spec.amplitude_mps2 * 2.0 * std::numbers::pi * n.spec.frequency_hz;
  }
  return 0.0;
}

double SimulatedBus::max_abs_second_derivative(int node) const {
  for (const NodeState& n : nodes_) {
    if (n.spec.node == node) {
      const double w = 2.0 * std::numbers::pi * n.spec.frequency_hz;
      return n.spec.amplitude_mps2 * w * w;
    }
  }
  return 0.0;
}

void SimulatedBus::lose(int node, std::int64_t from_ns, std::int64_t to_ns) {
  lost_.push_back({node, from_ns, to_ns, 0, 0});
  for (NodeState& n : nodes_)
    if (n.spec.node == node) prepare(n);
}
void SimulatedBus::delay(int node, std::int64_t from_ns, std::int64_t to_ns, std::int64_t extra_ns) {
  delayed_.push_back({node, from_ns, to_ns, extra_ns, 0});
}
void SimulatedBus::reboot(int node, std::int64_t at_ns, std::int64_t boot_time_ns, std::int64_t new_clock_us) {
  reboots_.push_back({node, at_ns, boot_time_ns, new_clock_us, false});
}
void SimulatedBus::stop(int node, std::int64_t at_ns) {
  for (NodeState& n : nodes_) {
    if (n.spec.node == node) {
      n.has_stop = true;
      n.stop_at_ns = at_ns;
    }
  }
}
void SimulatedBus::mark_invalid(int node, std::int64_t from_ns, std::int64_t to_ns) {
  invalid_.push_back({node, from_ns, to_ns, 0, 0});
}
void SimulatedBus::set_status(int node, std::uint8_t flags, std::int64_t from_ns, std::int64_t to_ns) {
  status_.push_back({node, from_ns, to_ns, 0, flags});
}

}  // namespace rimu::test
