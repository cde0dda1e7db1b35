#include "tools/sim/truth_file.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fdi/geometry.hpp"
#include "fdi/parity_matrix.hpp"

namespace rimu::sim {
namespace {

using nlohmann::ordered_json;

bool moves_the_value(FaultKind k) {
  return k == FaultKind::bias || k == FaultKind::ramp || k == FaultKind::stuck || k == FaultKind::noise ||
         k == FaultKind::intermittent;
}

std::string_view motion_name(MotionKind k) {
  switch (k) {
    case MotionKind::static_attitude: return "static";
    case MotionKind::sinusoids: return "sinusoids";
    case MotionKind::trajectory: return "trajectory";
  }
  return "unknown";
}

ordered_json optional_number(const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); }

ordered_json fault_json(const FaultSpec& f, double sigma_mps2) {
  ordered_json j;
  j["kind"] = to_string(f.kind);
  j["onset_s"] = f.onset_s;
  j["end_s"] = optional_number(f.end_s);
  switch (f.kind) {
    case FaultKind::bias:
    case FaultKind::intermittent:
      j["magnitude"] = f.magnitude_mps2;
      j["unit"] = "m/s^2";
      j["sigmas"] = std::abs(f.magnitude_mps2) / sigma_mps2;
      break;
    case FaultKind::ramp:
      j["magnitude"] = f.rate_mps2_per_s;
      j["unit"] = "m/s^2/s";
      j["sigmas"] = std::abs(f.rate_mps2_per_s) / sigma_mps2;  // per second of the ramp
      break;
    case FaultKind::noise:
      j["magnitude"] = f.noise_factor;
      j["unit"] = "factor";
      j["sigmas"] = f.noise_factor > 1.0 ? std::sqrt(f.noise_factor * f.noise_factor - 1.0) : 0.0;
      break;
    default:
      j["magnitude"] = nullptr;
      j["unit"] = nullptr;
      j["sigmas"] = nullptr;
      break;
  }
  if (f.kind == FaultKind::intermittent) {
    j["on_s"] = f.on_s;
    j["off_s"] = f.off_s;
  }
  j["line"] = f.source_line;
  return j;
}

// [begin, end) of the time a fault moves the value, for the pair list.
std::pair<double, double> value_span(const FaultSpec& f, double duration_s) {
  return {f.onset_s, f.end_s.value_or(duration_s)};
}

}  // namespace

ordered_json build_truth(const Simulation& sim, const OutputTotals& outputs) {
  if (!sim.finished()) throw std::logic_error("build_truth: the simulation has not run to its end");
  const Scenario& sc = sim.scenario();
  const SimulationCounts& c = sim.counts();
  ordered_json t;
  t["format"] = kTruthFormat;
  t["version"] = kTruthVersion;

  ordered_json& s = t["scenario"];
  s["file"] = sc.source_path;
  s["name"] = sc.name;
  s["description"] = sc.description;
  s["seed"] = sim.seed();
  s["rate_hz"] = sc.rate_hz;
  s["duration_s"] = sc.duration_s;
  s["start_time_ns"] = sim.start_time_ns();
  s["interface"] = sc.interface;
  s["can_id_base"] = sc.can_id_base;
  s["node_count"] = sc.node_count;
  s["motion"] = motion_name(sc.motion.kind);
  s["latency_ms"] = {sc.bus.latency.min_ms, sc.bus.latency.max_ms};
  s["drop_rate"] = sc.bus.drop_rate;

  ordered_json& cr = t["criteria"];
  cr["detectable_sigmas"] = sc.truth.detectable_sigmas;
  cr["marginal_sigmas"] = sc.truth.marginal_sigmas;
  cr["min_detect_s"] = sc.truth.min_detect_s;
  cr["flat_line_epochs"] = sc.truth.flat_line_epochs;
  cr["stale_after_s"] = sc.truth.stale_after_s;

  ordered_json& log = t["log"];
  log["frames"] = c.frames;
  log["sample_frames"] = c.sample_frames;
  log["error_frames"] = c.error_frames;
  log["background_frames"] = c.background_frames;
  ordered_json& bg = log["background"];
  for (int k = 0; k < kBackgroundKindCount; ++k) {
    bg[std::string(to_string(static_cast<BackgroundKind>(k)))] = c.background_by_kind[static_cast<std::size_t>(k)];
  }
  log["background_lost_bus_off"] = c.background_lost_bus_off;
  log["first_time_ns"] = c.first_time_ns;
  log["last_time_ns"] = c.last_time_ns;
  log["slcan_frames"] = outputs.slcan_frames ? ordered_json(*outputs.slcan_frames) : ordered_json(nullptr);
  log["slcan_skipped"] = outputs.slcan_skipped ? ordered_json(*outputs.slcan_skipped) : ordered_json(nullptr);

  ordered_json nodes = ordered_json::array();
  for (int i = 0; i < sc.node_count; ++i) {
    const NodeParameters& p = sim.nodes()[static_cast<std::size_t>(i)];
    const NodeCounts& n = sim.node_counts(i);
    const NodeExpectation& e = sim.expected().node(i);
    ordered_json j;
    j["node"] = p.node;
    j["can_id"] = p.can_id;
    j["axis"] = p.axis;
    j["sigma_mps2"] = p.sensor.sigma_mps2;
    j["bias_mps2"] = p.sensor.bias_mps2;
    j["bias_walk_mps2_per_sqrt_s"] = p.sensor.bias_walk_mps2_per_sqrt_s;
    j["range_mps2"] = p.sensor.range_mps2;
    ordered_json& clock = j["clock"];
    clock["offset_us"] = p.offset_us;
    clock["drift_ppm"] = p.drift_ppm;
    clock["phase_us"] = p.phase_us;
    clock["counter_start"] = p.counter_start;
    if (p.reboots) {
      clock["reboot"] = {{"at_s", p.reboot_at_s},
                         {"gap_s", p.reboot_gap_s},
                         {"counter", p.reboot_counter == CounterAfterReboot::continues ? "continues" : "restarts"},
                         {"clock_us", p.reboot_clock_us}};
    } else {
      clock["reboot"] = nullptr;
    }
    ordered_json& counts = j["counts"];
    counts["samples"] = n.samples;
    counts["delivered"] = n.delivered;
    counts["silent"] = n.silent;
    counts["dropped"] = n.dropped;
    counts["lost_bus_off"] = n.lost_bus_off;
    counts["no_value"] = n.no_value;
    counts["flagged"] = n.flagged;
    counts["reboots"] = n.reboots;
    ordered_json faults = ordered_json::array();
    for (const FaultSpec& f : sc.faults) {
      if (f.node == p.node) faults.push_back(fault_json(f, p.sensor.sigma_mps2));
    }
    j["faults"] = faults;
    ordered_json& ex = j["expected"];
    ex["state"] = to_string(e.state);
    ex["reason"] = to_string(e.reason);
    ex["detectable_by_s"] = optional_number(e.detectable_by_s);
    ex["marginal"] = e.marginal;
    ex["note"] = e.note;
    ex["max_deviation_sigmas"] = e.max_deviation_sigmas;
    j["declared_state"] = sc.declared_states.empty() ? ordered_json(nullptr)
                                                     : ordered_json(sc.declared_states[static_cast<std::size_t>(i)]);
    nodes.push_back(j);
  }
  t["nodes"] = nodes;

  // Pairs of nodes whose value faults overlap in time, with the angle between their fault
  // directions in parity space (the paper's Table 2: 78.43 deg for 1-4, 124.18 for 1-2).
  std::optional<fdi::ParityMatrix> parity;
  try {
    parity.emplace(fdi::Geometry::from_axes(sc.axes).axes());
  } catch (const std::invalid_argument&) {
    // Configured axes whose trapezoidal V does not exist in this order: no angles to give.
  }
  ordered_json pairs = ordered_json::array();
  for (int a = 1; a <= sc.node_count; ++a) {
    for (int b = a + 1; b <= sc.node_count; ++b) {
      bool overlap = false;
      double begin = sc.duration_s;
      double end = 0.0;
      for (const FaultSpec& fa : sc.faults) {
        if (fa.node != a || !moves_the_value(fa.kind)) continue;
        for (const FaultSpec& fb : sc.faults) {
          if (fb.node != b || !moves_the_value(fb.kind)) continue;
          const auto [a0, a1] = value_span(fa, sc.duration_s);
          const auto [b0, b1] = value_span(fb, sc.duration_s);
          const double lo = std::max(a0, b0);
          const double hi = std::min(a1, b1);
          if (hi <= lo) continue;
          overlap = true;
          begin = std::min(begin, lo);
          end = std::max(end, hi);
        }
      }
      if (!overlap) continue;
      pairs.push_back({{"nodes", {a, b}},
                       {"angle_deg",
                        parity ? ordered_json(parity->fault_direction_angle_deg(a - 1, b - 1)) : ordered_json(nullptr)},
                       {"overlap_s", {begin, end}}});
    }
  }
  t["fault_pairs"] = pairs;

  ordered_json events = ordered_json::array();
  for (const TimedBusEvent& e : sim.bus_events()) {
    events.push_back({{"time_s", static_cast<double>(e.time_ns) * 1e-9}, {"kind", to_string(e.kind)}});
  }
  t["bus_events"] = events;
  return t;
}

}  // namespace rimu::sim
