// Whole simulations, checked on what the host receives: decoded with the project's codec,
// the frames must show the clocks, the counters, the values and the faults the scenario set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "drivers/transport/node_id_map.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "tools/sim/motion_model.hpp"
#include "tools/sim/simulation.hpp"
#include "sim_test_support.hpp"

namespace rimu::sim {
namespace {

using testing::expected_frame_count;
using testing::expected_sample_count;
using testing::of_node;
using testing::run_all;
using testing::scenario_from;

constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;

double mean_value(const std::vector<SimulatedFrame>& frames, double from_s, double to_s) {
  double s = 0.0;
  int n = 0;
  for (const SimulatedFrame& f : frames) {
    if (f.sample_time_s >= from_s && f.sample_time_s < to_s && f.sample.has_value) {
      s += f.sample.specific_force_mps2;
      ++n;
    }
  }
  return n > 0 ? s / n : std::nan("");
}

TEST(Simulation, HealthyRunHasEverySampleInReceiveOrderAndDecodesToWhatWasSent) {
  Simulation sim(scenario_from("[scenario]\nduration_s = 10\n"), 1);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  ASSERT_TRUE(sim.finished());
  EXPECT_EQ(frames.size(), expected_frame_count(sim));
  EXPECT_NEAR(static_cast<double>(frames.size()), 7000.0, 7.0);
  EXPECT_EQ(sim.counts().frames, frames.size());
  EXPECT_EQ(sim.counts().sample_frames, frames.size());
  drivers::SampleDecoder decoder{drivers::NodeIdMap()};
  std::int64_t last = 0;
  for (const SimulatedFrame& f : frames) {
    ASSERT_GE(f.received.host_time_ns, last);
    last = f.received.host_time_ns;
    ASSERT_EQ(f.origin, FrameOrigin::sample);
    const std::optional<drivers::NodeSample> s = decoder.decode(f.received);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(*s, f.sample);
    // Latency from the sampling instant: within the default 0.1..5 ms (10 ms apart, no queueing).
    const double latency_ms = static_cast<double>(f.received.host_time_ns - kStart_ns) * 1e-6 - f.sample_time_s * 1e3;
    EXPECT_GE(latency_ms, 0.1 - 1e-6);
    EXPECT_LE(latency_ms, 5.0 + 1e-6);
  }
  EXPECT_EQ(decoder.counts().samples, frames.size());
  EXPECT_GT(sim.counts().first_time_ns, kStart_ns);
  EXPECT_LT(sim.counts().last_time_ns, kStart_ns + 10'010'000'000);
}

TEST(Simulation, NodeClocksDriftWithinTheDatasheetAndCountersRoll) {
  Simulation sim(scenario_from("[scenario]\nduration_s = 40\nrate_hz = 50\n"), 3);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  std::vector<double> drifts;
  for (int node = 1; node <= 7; ++node) {
    const std::vector<SimulatedFrame> f = of_node(frames, node);
    ASSERT_EQ(f.size(), expected_sample_count(sim.nodes()[static_cast<std::size_t>(node - 1)], 50.0, 40.0));
    // Unwrap the 24-bit timestamps; a 40 s run wraps twice.
    std::vector<double> clock_us;
    double base = 0.0;
    int wraps = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (i > 0 && f[i].sample.node_time_us < f[i - 1].sample.node_time_us) {
        base += 16'777'216.0;
        ++wraps;
      }
      clock_us.push_back(base + f[i].sample.node_time_us);
      if (i > 0) {
        EXPECT_EQ(f[i].sample.counter, (f[i - 1].sample.counter + 1) % 16);
      }
    }
    EXPECT_GE(wraps, 2);
    // Rate of the node clock against true time, from the ends of the run.
    const double rate =
        (clock_us.back() - clock_us.front()) * 1e-6 / (f.back().sample_time_s - f.front().sample_time_s);
    const double drift_ppm = (rate - 1.0) * 1e6;
    EXPECT_LE(std::abs(drift_ppm), 100.0 + 0.1);
    EXPECT_NEAR(drift_ppm, sim.nodes()[static_cast<std::size_t>(node - 1)].drift_ppm, 0.05);
    drifts.push_back(drift_ppm);
  }
  // Each node drew its own drift.
  std::sort(drifts.begin(), drifts.end());
  EXPECT_GT(drifts.back() - drifts.front(), 1.0);
}

TEST(Simulation, ValuesAreTheAxisProjectionOfGravityAtTheAttitude) {
  Simulation sim(scenario_from("[scenario]\nduration_s = 20\n[motion]\nroll_deg = 12\npitch_deg = -7\n"), 5);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  const std::array<double, 3> g = gravity_reaction_mps2(12.0, -7.0, kStandardGravity_mps2);
  for (int node = 1; node <= 7; ++node) {
    const auto& h = sim.nodes()[static_cast<std::size_t>(node - 1)].axis;
    const double expected = h[0] * g[0] + h[1] * g[1] + h[2] * g[2];
    EXPECT_NEAR(mean_value(of_node(frames, node), 0.0, 20.0), expected, 5 * 0.01 / std::sqrt(2000.0))
        << "node " << node;
  }
}

TEST(Simulation, SameSeedSameFramesAndBackgroundTrafficLeavesSamplesAlone) {
  const std::string base =
      "[scenario]\nduration_s = 5\n[[fault]]\nnode = 2\nkind = \"bias\"\nonset_s = 1\nmagnitude_mps2 = 0.1\n";
  Simulation a(scenario_from(base), 9);
  Simulation b(scenario_from(base), 9);
  Simulation c(scenario_from(base), 10);
  Simulation busy(scenario_from(base + "[bus.background]\nstandard_hz = 100\nfd_hz = 30\n"), 9);
  const std::vector<SimulatedFrame> fa = run_all(a);
  const std::vector<SimulatedFrame> fb = run_all(b);
  const std::vector<SimulatedFrame> fc = run_all(c);
  const std::vector<SimulatedFrame> fbusy = run_all(busy);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].received, fb[i].received);
  }
  // Another seed: other clocks, other noise; the counts may differ by a sample or two.
  const std::size_t common = std::min(fa.size(), fc.size());
  int differing = 0;
  for (std::size_t i = 0; i < common; ++i) differing += fa[i].received == fc[i].received ? 0 : 1;
  EXPECT_GT(differing, 0.9 * static_cast<double>(common));
  std::vector<drivers::ReceivedFrame> samples_only;
  for (const SimulatedFrame& f : fbusy) {
    if (f.origin == FrameOrigin::sample) samples_only.push_back(f.received);
  }
  EXPECT_GT(fbusy.size(), fa.size() + 500);
  ASSERT_EQ(samples_only.size(), fa.size());
  for (std::size_t i = 0; i < fa.size(); ++i) EXPECT_EQ(samples_only[i], fa[i].received);
}

TEST(Simulation, BiasRampAndNoiseFaultsShowInTheDecodedValues) {
  Simulation sim(scenario_from(R"([scenario]
duration_s = 20
[[fault]]
node = 1
kind = "bias"
onset_s = 10
magnitude_mps2 = 0.2
[[fault]]
node = 2
kind = "ramp"
onset_s = 10
rate_mps2_per_s = 0.1
[[fault]]
node = 3
kind = "noise"
onset_s = 10
noise_factor = 8
)"),
                 2);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  const auto n1 = of_node(frames, 1);
  EXPECT_NEAR(mean_value(n1, 10.0, 20.0) - mean_value(n1, 0.0, 10.0), 0.2, 0.003);
  const auto n2 = of_node(frames, 2);
  // The ramp is 0.1 m/s^2 per s: the 18-19 s mean is 0.85 above the 0-10 s level.
  EXPECT_NEAR(mean_value(n2, 18.0, 19.0) - mean_value(n2, 0.0, 10.0), 0.85, 0.005);
  const auto n3 = of_node(frames, 3);
  double s_before = 0.0;
  double s_after = 0.0;
  const double m_before = mean_value(n3, 0.0, 10.0);
  const double m_after = mean_value(n3, 10.0, 20.0);
  int nb = 0;
  int na = 0;
  for (const SimulatedFrame& f : n3) {
    const double v = f.sample.specific_force_mps2;
    if (f.sample_time_s < 10.0) {
      s_before += (v - m_before) * (v - m_before);
      ++nb;
    } else {
      s_after += (v - m_after) * (v - m_after);
      ++na;
    }
  }
  EXPECT_NEAR(std::sqrt(s_before / nb), 0.01, 0.001);
  EXPECT_NEAR(std::sqrt(s_after / na), 0.08, 0.006);
}

TEST(Simulation, DropoutLeavesACounterGapAndDropsAreCounted) {
  Simulation sim(scenario_from(R"([scenario]
duration_s = 10
[bus]
drop_rate = 0.05
[[fault]]
node = 4
kind = "dropout"
onset_s = 3
end_s = 3.5
)"),
                 4);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  const auto n4 = of_node(frames, 4);
  for (const SimulatedFrame& f : n4) EXPECT_FALSE(f.sample_time_s >= 3.0 && f.sample_time_s < 3.5) << f.sample_time_s;
  const NodeCounts& c = sim.node_counts(3);
  const NodeParameters& p = sim.nodes()[3];
  EXPECT_NEAR(static_cast<double>(c.silent), 50.0, 1.0);
  EXPECT_EQ(c.samples, expected_sample_count(p, 100.0, 10.0));
  EXPECT_EQ(c.delivered + c.dropped + c.silent, c.samples);
  EXPECT_EQ(c.delivered, n4.size());
  EXPECT_NEAR(static_cast<double>(c.dropped), 0.05 * 950, 25);
  // Every missing frame shows as a counter gap (modulo 16) of the samples taken meanwhile.
  const double true_period_s = 0.01 / (1.0 + p.drift_ppm * 1e-6);
  auto index_of = [&](const SimulatedFrame& f) {
    return static_cast<std::uint64_t>(
        std::llround((f.sample_time_s - p.phase_us * 1e-6 / (1.0 + p.drift_ppm * 1e-6)) / true_period_s));
  };
  std::uint64_t missing = index_of(n4.front()) + (c.samples - 1 - index_of(n4.back()));
  for (std::size_t i = 1; i < n4.size(); ++i) {
    const std::uint64_t gap = index_of(n4[i]) - index_of(n4[i - 1]);
    EXPECT_EQ(static_cast<std::uint64_t>((n4[i].sample.counter - n4[i - 1].sample.counter + 16) % 16), gap % 16);
    missing += gap - 1;
  }
  EXPECT_EQ(missing, c.dropped + c.silent);
}

TEST(Simulation, FlagsAndNoMeasurementReachTheWire) {
  Simulation sim(scenario_from(R"([scenario]
duration_s = 4
[[fault]]
node = 1
kind = "self_test"
onset_s = 1
[[fault]]
node = 2
kind = "over_temperature"
onset_s = 1
end_s = 2
[[fault]]
node = 3
kind = "no_measurement"
onset_s = 2
[[sensors.node]]
node = 5
range_mps2 = 4.0
)"),
                 6);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  drivers::SampleDecoder decoder{drivers::NodeIdMap()};
  for (const SimulatedFrame& f : frames) {
    const drivers::NodeSample s = *decoder.decode(f.received);
    const double t = f.sample_time_s;
    EXPECT_EQ((s.status & drivers::kNodeSelfTestFailed) != 0, s.node == 1 && t >= 1.0);
    EXPECT_EQ((s.status & drivers::kNodeOverTemperature) != 0, s.node == 2 && t >= 1.0 && t < 2.0);
    EXPECT_EQ(!s.has_value, s.node == 3 && t >= 2.0);
    EXPECT_EQ((s.status & drivers::kNodeSaturated) != 0, s.node == 5);
    if (s.node == 5) {
      EXPECT_NEAR(s.specific_force_mps2, 4.0, 1e-12);
    }
  }
  EXPECT_NEAR(static_cast<double>(decoder.counts().no_value), 200.0, 1.0);
  EXPECT_EQ(sim.expected().node(0).state, ExpectedState::invalid);
  EXPECT_EQ(sim.expected().node(1).state, ExpectedState::ok);
  EXPECT_EQ(sim.expected().node(2).state, ExpectedState::invalid);
  EXPECT_EQ(sim.expected().node(4).state, ExpectedState::invalid);
}

TEST(Simulation, RebootShowsAsATimestampJumpBackWithoutACounterGap) {
  Simulation sim(scenario_from(R"([scenario]
duration_s = 6
[[clocks.node]]
node = 3
offset_us = 9000000
reboot_at_s = 3
)"),
                 7);
  const auto n3 = of_node(run_all(sim), 3);
  int jumps = 0;
  for (std::size_t i = 1; i < n3.size(); ++i) {
    const std::uint32_t step = (n3[i].sample.node_time_us - n3[i - 1].sample.node_time_us) & 0xFFFFFFU;
    if (step != 10'000U) {
      ++jumps;
      EXPECT_LT(n3[i].sample.node_time_us, 11'000U);  // near 0 again
      EXPECT_GT(n3[i].sample_time_s, 3.0);
      EXPECT_EQ(n3[i].sample.counter, (n3[i - 1].sample.counter + 1) % 16);
    }
  }
  EXPECT_EQ(jumps, 1);
  EXPECT_EQ(sim.node_counts(2).reboots, 1U);
}

TEST(Simulation, BusOffSilencesTheBusBetweenItsErrorFrames) {
  Simulation sim(scenario_from(R"([scenario]
duration_s = 5
[bus.background]
extended_hz = 50
[[bus.event]]
at_s = 2
kind = "bus_off"
off_for_s = 0.5
)"),
                 8);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  std::vector<BusEventKind> events;
  for (const SimulatedFrame& f : frames) {
    const std::int64_t t = f.received.host_time_ns - kStart_ns;
    if (f.origin == FrameOrigin::bus_event) {
      events.push_back(f.bus_event);
      continue;
    }
    EXPECT_FALSE(t >= 2'000'000'000 && t < 2'500'000'000) << t;
  }
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0], BusEventKind::bus_off);
  EXPECT_EQ(events[1], BusEventKind::restarted);
  EXPECT_GT(sim.counts().background_lost_bus_off, 5U);
  for (int n = 0; n < 7; ++n) {
    EXPECT_NEAR(static_cast<double>(sim.node_counts(n).lost_bus_off), 50.0, 1.0);
    EXPECT_EQ(sim.expected().node(n).state, ExpectedState::ok);
  }
}

TEST(Simulation, PermanentBusOffMakesEveryNodeStaleOnceTheLogGoesOn) {
  // Nothing is received after the bus-off: the log ends with it, and so does a replay, at a
  // moment every node was still fresh.
  Simulation ends(scenario_from("[scenario]\nduration_s = 5\n[[bus.event]]\nat_s = 2\nkind = \"bus_off\"\n"), 8);
  run_all(ends);
  EXPECT_EQ(ends.counts().last_time_ns, kStart_ns + 2'000'000'000);
  for (int n = 0; n < 7; ++n) EXPECT_EQ(ends.expected().node(n).state, ExpectedState::ok);
  // A later error frame from the controller carries the log on: by then every node is stale.
  Simulation goes_on(scenario_from("[scenario]\nduration_s = 5\n[[bus.event]]\nat_s = 2\nkind = \"bus_off\"\n"
                                   "[[bus.event]]\nat_s = 4.5\nkind = \"rx_overflow\"\n"),
                     8);
  run_all(goes_on);
  for (int n = 0; n < 7; ++n) EXPECT_EQ(goes_on.expected().node(n).state, ExpectedState::stale);
}

TEST(Simulation, LatencyTailAtOneKilohertzKeepsEachNodeInOrder) {
  Simulation sim(scenario_from(R"([scenario]
duration_s = 5
rate_hz = 1000
[bus]
tail_probability = 0.02
tail_max_ms = 30
)"),
                 12);
  const std::vector<SimulatedFrame> frames = run_all(sim);
  EXPECT_EQ(frames.size(), expected_frame_count(sim));
  std::map<int, std::int64_t> last_by_node;
  std::map<int, std::uint8_t> counter_by_node;
  int late = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const SimulatedFrame& f = frames[i];
    if (i > 0) {
      ASSERT_GE(f.received.host_time_ns, frames[i - 1].received.host_time_ns);
    }
    const int node = f.sample.node;
    if (last_by_node.count(node)) {
      EXPECT_GE(f.received.host_time_ns, last_by_node[node]);
      EXPECT_EQ(f.sample.counter, (counter_by_node[node] + 1) % 16);  // nothing lost, nothing reordered
    }
    last_by_node[node] = f.received.host_time_ns;
    counter_by_node[node] = f.sample.counter;
    if (static_cast<double>(f.received.host_time_ns - kStart_ns) * 1e-9 - f.sample_time_s > 0.005) ++late;
  }
  EXPECT_GT(late, 700);  // 2 % tail, and frames queued behind a late one are late too
}

TEST(Simulation, TrajectoryIsFollowed) {
  const std::string csv = testing::temp_path("traj.csv");
  testing::write_file(csv, "0,0,0,9.8\n2,0,0,9.8\n4,3,0,9.8\n10,3,0,9.8\n");
  Simulation sim(parse_scenario("[scenario]\nduration_s = 10\n[motion]\nkind = \"trajectory\"\ntrajectory_csv = \"" +
                                    testing::temp_name("traj.csv") + "\"\n",
                                ::testing::TempDir() + "t.toml"),
                 3);
  const auto n1 = of_node(run_all(sim), 1);
  const auto& h = sim.nodes()[0].axis;
  EXPECT_NEAR(mean_value(n1, 0.0, 2.0), h[2] * 9.8, 0.003);
  EXPECT_NEAR(mean_value(n1, 5.0, 10.0), h[0] * 3.0 + h[2] * 9.8, 0.003);
  EXPECT_NEAR(mean_value(n1, 2.9, 3.1), h[0] * 1.5 + h[2] * 9.8, 0.01);
  std::remove(csv.c_str());
}

}  // namespace
}  // namespace rimu::sim
