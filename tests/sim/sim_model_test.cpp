// The simulator's parts one at a time: random streams, node clocks, faults, the sensor, the
// motion, the bus, error frames and background traffic (decoded by the project's codec).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "drivers/node_sample.hpp"
#include "drivers/transport/bus_state.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "tools/sim/bus_delivery.hpp"
#include "tools/sim/bus_traffic.hpp"
#include "tools/sim/motion_model.hpp"
#include "tools/sim/node_faults.hpp"
#include "tools/sim/node_timebase.hpp"
#include "tools/sim/random_stream.hpp"
#include "tools/sim/sensor_channel.hpp"
#include "sim_test_support.hpp"

namespace rimu::sim {
namespace {

constexpr double kNodeClockModulus_us = 16'777'216.0;

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(RandomStream, IsDeterministicPerSeedPurposeAndIndex) {
  RandomStream a(7, RandomPurpose::node_sensor, 3);
  RandomStream b(7, RandomPurpose::node_sensor, 3);
  RandomStream other_index(7, RandomPurpose::node_sensor, 4);
  RandomStream other_purpose(7, RandomPurpose::node_bus, 3);
  RandomStream other_seed(8, RandomPurpose::node_sensor, 3);
  const std::uint64_t first = a.next();
  EXPECT_EQ(first, b.next());
  EXPECT_NE(first, other_index.next());
  EXPECT_NE(first, other_purpose.next());
  EXPECT_NE(first, other_seed.next());
}

// The first draws of one stream, recorded before the generator moved to tools/random: every
// log rimu-sim writes is computed from these streams, so a change here changes them all.
TEST(RandomStream, FirstDrawsOfAFixedSeedPurposeAndIndexArePinned) {
  RandomStream r(7, RandomPurpose::node_sensor, 3);
  EXPECT_EQ(r.next(), 0x60ae8714b0337f18ULL);
  EXPECT_EQ(r.next(), 0x034375f6cdc3f3c9ULL);
  EXPECT_EQ(r.next(), 0xfbc2af1930cffc35ULL);
  EXPECT_EQ(r.next(), 0xf1c0cdabf93d0181ULL);
  EXPECT_EQ(r.uniform(), 0x1.3e659ca424418p-3);
  EXPECT_EQ(r.uniform(), 0x1.1280bb208f468p-1);
  EXPECT_EQ(r.uniform(), 0x1.33e0c948fa9b4p-2);
  EXPECT_EQ(r.uniform(-2.0, 5.0), 0x1.3d946ee7f680ap+0);
  EXPECT_EQ(r.below(10), 4U);
  EXPECT_EQ(r.below(10), 6U);
  EXPECT_EQ(r.below(10), 2U);
  EXPECT_EQ(r.exponential(0.5), 0x1.99bb21a18c7p-2);
  EXPECT_EQ(r.normal(), -0x1.2c6106e2b3c3ep-4);
  EXPECT_EQ(r.normal(), 0x1.59c7d2e083824p-2);  // the spare of the pair
  EXPECT_EQ(r.normal(), -0x1.65ca1cbe6c156p-1);
  EXPECT_EQ(RandomStream(1, RandomPurpose::background, 0).next(), 0x2a1761056dcb2eb5ULL);
}

TEST(RandomStream, DistributionsHaveTheirMoments) {
  RandomStream r(1, RandomPurpose::node_sensor, 1);
  std::vector<double> n;
  std::vector<double> u;
  std::vector<double> e;
  for (int i = 0; i < 200'000; ++i) {
    n.push_back(r.normal());
    const double x = r.uniform();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    u.push_back(x);
    e.push_back(r.exponential(2.0));
  }
  EXPECT_NEAR(mean(n), 0.0, 0.01);
  EXPECT_NEAR(stddev(n), 1.0, 0.01);
  EXPECT_NEAR(mean(u), 0.5, 0.005);
  EXPECT_NEAR(mean(e), 2.0, 0.03);
  std::vector<int> hist(5, 0);
  for (int i = 0; i < 50'000; ++i) ++hist[r.below(5)];
  for (const int h : hist) EXPECT_NEAR(h, 10'000, 500);
}

NodeParameters node_with_clock(double offset_us, double drift_ppm, double phase_us, int counter_start) {
  NodeParameters p;
  p.node = 1;
  p.offset_us = offset_us;
  p.drift_ppm = drift_ppm;
  p.phase_us = phase_us;
  p.counter_start = counter_start;
  return p;
}

TEST(NodeTimebase, StepsByOnePeriodOfItsOwnClockAndWraps) {
  // 100 ppm fast: its 10 ms period lasts 10 ms / 1.0001 of true time.
  NodeTimebase tb(node_with_clock(kNodeClockModulus_us - 25'000.0, 100.0, 500.0, 14), 100.0, 1.0);
  std::vector<SampleInstant> s;
  SampleInstant i;
  while (tb.next(i)) s.push_back(i);
  ASSERT_EQ(s.size(), 100U);  // (0.5 ms + k * 10 ms) / 1.0001 < 1 s for k = 0..99
  EXPECT_NEAR(s[0].time_s, 500e-6 / 1.0001, 1e-12);
  EXPECT_EQ(s[0].node_time_us, 16'777'216U - 25'000U + 500U);
  EXPECT_EQ(s[0].counter, 14);
  EXPECT_EQ(s[1].counter, 15);
  EXPECT_EQ(s[2].counter, 0);
  bool wrapped = false;
  for (std::size_t k = 1; k < s.size(); ++k) {
    EXPECT_NEAR(s[k].time_s - s[k - 1].time_s, 0.01 / 1.0001, 1e-12);
    const std::uint32_t step = (s[k].node_time_us - s[k - 1].node_time_us) & 0xFFFFFFU;
    EXPECT_EQ(step, 10'000U);
    wrapped = wrapped || s[k].node_time_us < s[k - 1].node_time_us;
    EXPECT_LT(s[k].node_time_us, 1U << 24U);
    EXPECT_EQ(s[k].counter, (s[k - 1].counter + 1) % 16);
  }
  EXPECT_TRUE(wrapped);
}

TEST(NodeTimebase, RebootRestartsTheClockNearZeroAndTheCounterCarriesOn) {
  NodeParameters p = node_with_clock(5'000'000.0, 0.0, 0.0, 3);
  p.reboots = true;
  p.reboot_at_s = 0.5;
  p.reboot_gap_s = 0.1;
  p.reboot_counter = CounterAfterReboot::continues;
  p.reboot_clock_us = 200.0;
  p.reboot_phase_us = 1000.0;
  NodeTimebase tb(p, 100.0, 1.0);
  std::vector<SampleInstant> s;
  SampleInstant i;
  while (tb.next(i)) s.push_back(i);
  std::size_t boot = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k].first_after_reboot) boot = k;
  }
  ASSERT_EQ(boot, 50U);  // samples at 0, 10, ..., 490 ms
  EXPECT_NEAR(s[boot].time_s, 0.601, 1e-9);
  EXPECT_EQ(s[boot].node_time_us, 1200U);
  EXPECT_LT(s[boot].node_time_us, s[boot - 1].node_time_us);
  EXPECT_EQ(s[boot].counter, (s[boot - 1].counter + 1) % 16);  // no counter gap: a reboot
  for (const SampleInstant& x : s) EXPECT_FALSE(x.time_s > 0.49 + 1e-9 && x.time_s < 0.6) << x.time_s;
  EXPECT_EQ(s.size(), 50U + 40U);  // 0.601 .. 0.991
}

TEST(NodeTimebase, RebootCanRestartTheCounter) {
  NodeParameters p = node_with_clock(0.0, 0.0, 0.0, 9);
  p.reboots = true;
  p.reboot_at_s = 0.2;
  p.reboot_counter = CounterAfterReboot::restarts;
  NodeTimebase tb(p, 50.0, 0.5);
  SampleInstant i;
  bool seen = false;
  while (tb.next(i)) {
    if (i.first_after_reboot) {
      EXPECT_EQ(i.counter, 0);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
}

FaultSpec fault(FaultKind kind, double onset, std::optional<double> end = {}) {
  FaultSpec f;
  f.node = 1;
  f.kind = kind;
  f.onset_s = onset;
  f.end_s = end;
  return f;
}

TEST(NodeFaults, EachKindHasItsEffectOnlyWhileActive) {
  FaultSpec bias = fault(FaultKind::bias, 1.0, 3.0);
  bias.magnitude_mps2 = 0.5;
  FaultSpec ramp = fault(FaultKind::ramp, 2.0);
  ramp.rate_mps2_per_s = 0.1;
  FaultSpec noise = fault(FaultKind::noise, 4.0);
  noise.noise_factor = 3.0;
  FaultSpec noise2 = fault(FaultKind::noise, 5.0);
  noise2.noise_factor = 2.0;
  FaultSpec other_node = fault(FaultKind::dropout, 0.0);
  other_node.node = 2;
  const NodeFaults f({bias, ramp, noise, noise2, fault(FaultKind::stuck, 6.0, 7.0), fault(FaultKind::dropout, 8.0, 9.0),
                      fault(FaultKind::self_test, 10.0), fault(FaultKind::over_temperature, 11.0, 12.0),
                      fault(FaultKind::no_measurement, 12.5, 13.0), other_node},
                     1);
  EXPECT_EQ(f.faults().size(), 9U);
  EXPECT_EQ(f.at(0.5).offset_mps2, 0.0);
  EXPECT_FALSE(f.at(0.5).silent);
  EXPECT_EQ(f.at(1.5).offset_mps2, 0.5);
  EXPECT_NEAR(f.at(2.5).offset_mps2, 0.5 + 0.05, 1e-12);  // bias and ramp add
  EXPECT_NEAR(f.at(3.5).offset_mps2, 0.15, 1e-12);        // bias over, ramp goes on
  EXPECT_EQ(f.at(4.5).noise_factor, 3.0);
  EXPECT_EQ(f.at(5.5).noise_factor, 6.0);  // factors multiply
  EXPECT_TRUE(f.at(6.5).stuck);
  EXPECT_FALSE(f.at(7.0).stuck);  // end is exclusive
  EXPECT_TRUE(f.at(8.5).silent);
  EXPECT_FALSE(f.at(9.5).silent);
  EXPECT_EQ(f.at(10.5).flags, drivers::kNodeSelfTestFailed);
  EXPECT_EQ(f.at(11.5).flags, drivers::kNodeSelfTestFailed | drivers::kNodeOverTemperature);
  EXPECT_TRUE(f.at(12.7).no_measurement);
  EXPECT_FALSE(f.at(13.1).no_measurement);
}

TEST(NodeFaults, IntermittentFaultSwitchesOnAndOff) {
  FaultSpec f = fault(FaultKind::intermittent, 2.0, 10.0);
  f.magnitude_mps2 = 1.0;
  f.on_s = 0.5;
  f.off_s = 1.5;
  const NodeFaults nf({f}, 1);
  EXPECT_EQ(nf.at(1.9).offset_mps2, 0.0);
  EXPECT_EQ(nf.at(2.1).offset_mps2, 1.0);
  EXPECT_EQ(nf.at(2.6).offset_mps2, 0.0);
  EXPECT_EQ(nf.at(4.2).offset_mps2, 1.0);
  EXPECT_EQ(nf.at(4.6).offset_mps2, 0.0);
  EXPECT_EQ(nf.at(10.2).offset_mps2, 0.0);
}

TEST(SimMotion, GravityReactionFollowsRollAndPitch) {
  const auto level = gravity_reaction_mps2(0.0, 0.0, 9.8);
  EXPECT_DOUBLE_EQ(level[2], 9.8);
  const auto rolled = gravity_reaction_mps2(90.0, 0.0, 9.8);
  EXPECT_NEAR(rolled[1], 9.8, 1e-12);
  EXPECT_NEAR(rolled[2], 0.0, 1e-12);
  const auto pitched = gravity_reaction_mps2(0.0, 30.0, 9.8);
  EXPECT_NEAR(pitched[0], -4.9, 1e-12);
  EXPECT_NEAR(pitched[2], 9.8 * std::cos(std::numbers::pi / 6.0), 1e-12);
  const auto both = gravity_reaction_mps2(20.0, -35.0, 9.8);
  EXPECT_NEAR(std::hypot(both[0], both[1], both[2]), 9.8, 1e-12);
}

TEST(SimMotion, ProjectionOfStaticSinusoidsAndTrajectory) {
  MotionSpec m;
  const std::array<double, 3> axis = {0.6, 0.0, 0.8};
  AxisProjection still(m, axis);
  EXPECT_NEAR(still.specific_force_mps2(3.0), 0.8 * kStandardGravity_mps2, 1e-12);

  m.kind = MotionKind::sinusoids;
  m.sinusoids = {{0, 2.0, 0.5, 90.0}, {1, 5.0, 1.0, 0.0}};  // y is orthogonal to the axis
  AxisProjection moving(m, axis);
  EXPECT_NEAR(moving.specific_force_mps2(0.0), 0.8 * kStandardGravity_mps2 + 0.6 * 2.0, 1e-12);
  EXPECT_NEAR(moving.specific_force_mps2(1.0), 0.8 * kStandardGravity_mps2 + 0.6 * 2.0 * std::cos(std::numbers::pi),
              1e-12);

  m.kind = MotionKind::trajectory;
  m.trajectory = {{0.0, {0.0, 0.0, 10.0}}, {1.0, {1.0, 0.0, 10.0}}, {3.0, {1.0, 0.0, 12.0}}};
  AxisProjection path(m, axis);
  EXPECT_NEAR(path.specific_force_mps2(0.0), 8.0, 1e-12);
  EXPECT_NEAR(path.specific_force_mps2(0.5), 0.3 + 8.0, 1e-12);
  EXPECT_NEAR(path.specific_force_mps2(2.0), 0.6 + 0.8 * 11.0, 1e-12);
  EXPECT_NEAR(path.specific_force_mps2(5.0), 0.6 + 0.8 * 12.0, 1e-12);  // held after the end
}

NodeParameters sensor_node(double sigma, double range) {
  NodeParameters p;
  p.node = 1;
  p.axis = {0.0, 0.0, 1.0};
  p.sensor.sigma_mps2 = sigma;
  p.sensor.range_mps2 = range;
  return p;
}

TEST(SensorChannel, NoiseIsQuantisedToTheLsbAroundTheProjection) {
  SensorChannel ch(sensor_node(0.01, 150.0), MotionSpec{}, NodeFaults({}, 1), 5);
  std::vector<double> v;
  for (int i = 0; i < 20'000; ++i) {
    const SensorReading r = ch.read(i * 0.01);
    ASSERT_TRUE(r.transmitted);
    ASSERT_TRUE(r.has_value);
    ASSERT_EQ(r.status, 0);
    EXPECT_EQ(r.deviation_sigmas, 0.0);
    v.push_back(r.raw * 1e-6);
  }
  EXPECT_NEAR(mean(v), kStandardGravity_mps2, 4 * 0.01 / std::sqrt(20'000.0));
  EXPECT_NEAR(stddev(v), 0.01, 0.0003);
}

TEST(SensorChannel, ClampsAtItsRangeAndFlagsSaturation) {
  SensorChannel ch(sensor_node(0.01, 5.0), MotionSpec{}, NodeFaults({}, 1), 5);
  const SensorReading r = ch.read(0.0);
  EXPECT_EQ(r.raw, 5'000'000);
  EXPECT_EQ(r.status, drivers::kNodeSaturated);
  MotionSpec upside_down;
  upside_down.roll_deg = 180.0;
  SensorChannel low(sensor_node(0.01, 5.0), upside_down, NodeFaults({}, 1), 5);
  EXPECT_EQ(low.read(0.0).raw, -5'000'000);
}

TEST(SensorChannel, StuckHoldsTheLastValueBeforeTheOnset) {
  SensorChannel ch(sensor_node(0.01, 150.0), MotionSpec{}, NodeFaults({fault(FaultKind::stuck, 1.0, 2.0)}, 1), 9);
  std::int32_t before = 0;
  std::set<std::int32_t> while_stuck;
  std::set<std::int32_t> after;
  for (int i = 0; i < 300; ++i) {
    const double t = i * 0.01;
    const SensorReading r = ch.read(t);
    if (t < 1.0) before = r.raw;
    if (t >= 1.0 && t < 2.0) while_stuck.insert(r.raw);
    if (t >= 2.0) after.insert(r.raw);
  }
  ASSERT_EQ(while_stuck.size(), 1U);
  EXPECT_EQ(*while_stuck.begin(), before);
  EXPECT_GT(after.size(), 90U);
}

TEST(SensorChannel, FlagsAndNoMeasurementAndSilence) {
  SensorChannel ch(sensor_node(0.01, 150.0), MotionSpec{},
                   NodeFaults({fault(FaultKind::no_measurement, 1.0, 2.0), fault(FaultKind::dropout, 3.0, 4.0),
                               fault(FaultKind::over_temperature, 5.0)},
                              1),
                   9);
  EXPECT_TRUE(ch.read(0.5).has_value);
  EXPECT_FALSE(ch.read(1.5).has_value);
  EXPECT_TRUE(ch.read(2.5).transmitted);
  EXPECT_FALSE(ch.read(3.5).transmitted);
  EXPECT_EQ(ch.read(5.5).status, drivers::kNodeOverTemperature);
}

TEST(SensorChannel, DeviationCountsBiasFaultsAndExcessNoiseInSigmas) {
  FaultSpec bias = fault(FaultKind::bias, 1.0);
  bias.magnitude_mps2 = 0.08;
  FaultSpec noise = fault(FaultKind::noise, 2.0);
  noise.noise_factor = 5.0;
  SensorChannel ch(sensor_node(0.01, 150.0), MotionSpec{}, NodeFaults({bias, noise}, 1), 9);
  EXPECT_EQ(ch.read(0.5).deviation_sigmas, 0.0);
  EXPECT_NEAR(ch.read(1.5).deviation_sigmas, 8.0, 1e-9);
  EXPECT_NEAR(ch.read(2.5).deviation_sigmas, std::hypot(8.0, std::sqrt(24.0)), 1e-9);
  std::vector<double> shifted;
  shifted.reserve(5000);
  for (int i = 0; i < 5000; ++i) shifted.push_back(ch.read(3.0 + i * 0.01).raw * 1e-6);
  EXPECT_NEAR(mean(shifted), kStandardGravity_mps2 + 0.08, 4 * 0.05 / std::sqrt(5000.0));
  EXPECT_NEAR(stddev(shifted), 0.05, 0.002);
}

TEST(SensorChannel, BiasWalkGrowsWithTheSquareRootOfTime) {
  // Over many independent nodes, the walk after T seconds has sigma q sqrt(T).
  std::vector<double> end_offsets;
  for (int n = 0; n < 400; ++n) {
    NodeParameters p = sensor_node(1e-4, 150.0);
    p.node = n + 1;
    p.sensor.bias_walk_mps2_per_sqrt_s = 0.01;
    SensorChannel ch(p, MotionSpec{}, NodeFaults({}, p.node), 77);
    SensorReading r;
    for (int i = 0; i <= 400; ++i) r = ch.read(i * 0.01);  // 4 s
    end_offsets.push_back(r.raw * 1e-6 - kStandardGravity_mps2);
  }
  EXPECT_NEAR(stddev(end_offsets), 0.01 * 2.0, 0.003);
}

TEST(BusDelivery, LatencyIsWithinItsBoundsAndFramesStayInOrder) {
  BusSpec bus;
  const std::vector<BusOffWindow> none;
  NodeBusDelivery d(bus, &none, 3, 1);
  std::int64_t last = 0;
  for (int i = 0; i < 5000; ++i) {
    const double t = i * 0.001;  // 1 kHz: delays of up to 5 ms overlap the next samples
    std::int64_t rx = 0;
    ASSERT_EQ(d.deliver(t, rx), NodeBusDelivery::Outcome::delivered);
    EXPECT_GE(rx, to_ns(t + 0.1e-3));
    EXPECT_GE(rx, last);
    last = rx;
  }
}

TEST(BusDelivery, TailDelaysAreRareAndBounded) {
  BusSpec bus;
  bus.latency.tail_probability = 0.05;
  bus.latency.tail_max_ms = 30.0;
  const std::vector<BusOffWindow> none;
  NodeBusDelivery d(bus, &none, 3, 1);
  int late = 0;
  for (int i = 0; i < 10'000; ++i) {
    const double t = i * 0.1;  // far apart: no queueing behind a late frame
    std::int64_t rx = 0;
    d.deliver(t, rx);
    const double latency_ms = static_cast<double>(rx - to_ns(t)) * 1e-6;
    EXPECT_LE(latency_ms, 30.0 + 1e-6);
    EXPECT_GE(latency_ms, 0.1 - 1e-6);
    if (latency_ms > 5.0) ++late;
  }
  EXPECT_NEAR(late, 500, 80);
}

TEST(BusDelivery, DropsAtItsRateAndLosesEverythingWhileBusOff) {
  BusSpec bus;
  bus.drop_rate = 0.1;
  bus.events.push_back({2.0, BusEventKind::bus_off, 1.0});
  const std::vector<BusOffWindow> windows = bus_off_windows(bus);
  ASSERT_EQ(windows.size(), 1U);
  NodeBusDelivery d(bus, &windows, 3, 1);
  int dropped = 0;
  int off = 0;
  for (int i = 0; i < 10'000; ++i) {
    const double t = i * 0.0005;
    std::int64_t rx = 0;
    const auto outcome = d.deliver(t, rx);
    if (outcome == NodeBusDelivery::Outcome::dropped) ++dropped;
    if (outcome == NodeBusDelivery::Outcome::bus_off) {
      ++off;
      EXPECT_GE(t, 2.0 - 0.006);
      EXPECT_LT(t, 3.0);
    }
    if (outcome == NodeBusDelivery::Outcome::delivered) {
      EXPECT_FALSE(rx >= 2'000'000'000 && rx < 3'000'000'000);
    }
  }
  EXPECT_NEAR(dropped, 1000, 120);
  EXPECT_NEAR(off, 0.9 * 2000, 100);
}

TEST(BusEvents, ErrorFramesMeanWhatTheyNameToTheProjectsBusState) {
  auto state_after = [](std::initializer_list<BusEventKind> kinds) {
    drivers::BusState s;
    std::int64_t t = 1;
    for (const BusEventKind k : kinds) {
      const drivers::CanFrame f = bus_event_frame(k);
      EXPECT_TRUE(f.error);
      EXPECT_EQ(f.length, 8);
      s.apply(f, t++);
    }
    return s;
  };
  EXPECT_TRUE(state_after({BusEventKind::error_warning}).error_warning);
  EXPECT_FALSE(state_after({BusEventKind::error_warning}).error_passive);
  EXPECT_EQ(state_after({BusEventKind::error_warning}).tx_error_count, 96);
  EXPECT_TRUE(state_after({BusEventKind::error_passive}).error_passive);
  EXPECT_FALSE(state_after({BusEventKind::error_passive, BusEventKind::error_active}).error_passive);
  EXPECT_TRUE(state_after({BusEventKind::bus_off}).bus_off);
  const drivers::BusState restarted = state_after({BusEventKind::bus_off, BusEventKind::restarted});
  EXPECT_EQ(restarted.restarts, 1U);
  EXPECT_EQ(restarted.bus_off_entries, 1U);
  EXPECT_EQ(state_after({BusEventKind::rx_overflow}).rx_overflows, 1U);
  const drivers::BusState bus_error = state_after({BusEventKind::bus_error});
  EXPECT_EQ(bus_error.bus_errors, 1U);
  EXPECT_EQ(bus_error.protocol_violations, 1U);
}

TEST(BusEvents, TimelineAddsTheRestartThatEndsABusOff) {
  BusSpec bus;
  bus.events.push_back({5.0, BusEventKind::bus_off, 0.5});
  bus.events.push_back({1.0, BusEventKind::error_passive, std::nullopt});
  bus.events.push_back({9.0, BusEventKind::bus_off, 5.0});  // ends after the scenario: no restart
  const std::vector<TimedBusEvent> t = bus_event_timeline(bus, 10.0);
  ASSERT_EQ(t.size(), 4U);
  EXPECT_EQ(t[0].kind, BusEventKind::error_passive);
  EXPECT_EQ(t[1].kind, BusEventKind::bus_off);
  EXPECT_EQ(t[2].kind, BusEventKind::restarted);
  EXPECT_EQ(t[2].time_ns, 5'500'000'000);
  EXPECT_EQ(t[3].kind, BusEventKind::bus_off);
}

TEST(BackgroundTraffic, EachKindIsWhatTheDecoderCallsItAndComesAtItsRate) {
  const drivers::NodeIdMap map;
  const std::vector<BusOffWindow> none;
  for (int k = 0; k < kBackgroundKindCount; ++k) {
    const auto kind = static_cast<BackgroundKind>(k);
    BackgroundStream s(kind, 200.0, 10.0, map, 11, &none);
    drivers::SampleDecoder decoder(map);
    std::int64_t t = 0;
    std::int64_t last = 0;
    drivers::CanFrame f;
    bool lost = true;
    int n = 0;
    while (s.next(t, f, lost)) {
      EXPECT_FALSE(lost);
      EXPECT_GE(t, last);
      last = t;
      EXPECT_FALSE(decoder.decode({f, t, 0}).has_value()) << to_string(kind);
      ++n;
    }
    EXPECT_NEAR(n, 2000, 160) << to_string(kind);
    const drivers::FrameCounts& c = decoder.counts();
    const std::uint64_t expected = static_cast<std::uint64_t>(n);
    switch (kind) {
      case BackgroundKind::standard: EXPECT_EQ(c.unknown_id, expected); break;
      case BackgroundKind::extended: EXPECT_EQ(c.extended_frames, expected); break;
      case BackgroundKind::remote: EXPECT_EQ(c.remote_frames, expected); break;
      case BackgroundKind::fd: EXPECT_EQ(c.fd_frames, expected); break;
      case BackgroundKind::wrong_length: EXPECT_EQ(c.wrong_length, expected); break;
    }
    EXPECT_EQ(c.samples, 0U);
  }
}

}  // namespace
}  // namespace rimu::sim
