// NodeClock against simulated nodes whose true sampling instants are known.

#include "drivers/alignment/node_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "drivers/alignment/node_sequencer.hpp"
#include "tests/alignment/simulated_nodes.hpp"

namespace rimu::drivers::alignment {
namespace {

constexpr std::int64_t kHostStart_ns = 1'700'000'000'000'000'000;
constexpr std::int64_t kSecond_ns = 1'000'000'000;

// Timing errors (estimated - true sampling instant, ns) of each sample, seen as the sample
// arrives (the newest point, the hardest place for the estimate), bucketed by the time since
// the node's first sample.
struct ErrorTally {
  double sum_sq = 0.0;
  double max_abs = 0.0;
  std::size_t n = 0;
  void add(double e) {
    sum_sq += e * e;
    max_abs = std::max(max_abs, std::abs(e));
    ++n;
  }
  double rms() const { return n == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(n)); }
};

struct ConvergenceRun {
  ErrorTally first_second_after_settle;  // [2 s, 3 s)
  ErrorTally after_settle;               // [2 s, end)
  double worst_drift_error_ppm = 0.0;    // at the end
};

// Runs 7 simulated nodes through the real sequencer and clock; pools over `seeds`.
struct PooledRun {
  ErrorTally first_second_after_settle;  // samples 2-3 s after the node's first
  ErrorTally after_settle;               // samples from 2 s on
  ErrorTally late;                       // samples from 10 s on
  ErrorTally reported_tau;               // NodeClock::timing_sigma_ns of the samples from 2 s on
  double worst_drift_error_ppm = 0.0;    // at the end of each run
  std::uint64_t step_resets = 0;
};

PooledRun run_nodes(double rate_hz, std::uint64_t first_seed, int seeds, double seconds,
                    test::LatencyModel latency = {}, double wander_ppm = 0.0) {
  PooledRun run;
  for (std::uint64_t seed = first_seed; seed < first_seed + static_cast<std::uint64_t>(seeds); ++seed) {
    auto specs = test::SimulatedBus::random_nodes(7, seed);
    for (auto& s : specs) s.drift_wander_ppm = wander_ppm;
    test::SimulatedBus bus(specs, rate_hz, latency, seed * 7919 + 1, kHostStart_ns);
    std::vector<NodeSequencer> sequencers(7, NodeSequencer(1e6 / rate_hz));
    std::vector<NodeClock> clocks(7);
    std::vector<std::int64_t> first_ns(7, -1);
    const auto end_ns = kHostStart_ns + static_cast<std::int64_t>(seconds * 1e9);
    double last_true_drift[7] = {};
    for (;;) {
      const test::SimulatedSample s = bus.next();
      if (s.sample.host_time_ns > end_ns) break;
      const auto k = static_cast<std::size_t>(s.sample.node - 1);
      const Arrival a = sequencers[k].classify(s.sample.node_time_us, s.sample.counter, s.sample.host_time_ns);
      EXPECT_TRUE(a.kind == ArrivalKind::kFirst || a.kind == ArrivalKind::kInOrder);
      clocks[k].observe(a.node_time_us, s.sample.host_time_ns);
      if (first_ns[k] < 0) first_ns[k] = s.true_instant_ns;
      const double age_s = static_cast<double>(s.true_instant_ns - first_ns[k]) * 1e-9;
      // The newest sample is where the estimate is weakest (it is extrapolated), and it is
      // the one the aligner interpolates with.
      const double err = static_cast<double>(clocks[k].host_time_ns(a.node_time_us) - s.true_instant_ns);
      if (age_s >= 2.0) {
        run.after_settle.add(err);
        run.reported_tau.add(clocks[k].timing_sigma_ns(a.node_time_us));
      }
      if (age_s >= 2.0 && age_s < 3.0) run.first_second_after_settle.add(err);
      if (age_s >= 10.0) run.late.add(err);
      const double t_s = static_cast<double>(s.true_instant_ns - kHostStart_ns) * 1e-9;
      last_true_drift[k] =
          specs[k].drift_ppm + wander_ppm * std::sin(2.0 * 3.141592653589793 * t_s / specs[k].drift_wander_period_s);
    }
    for (std::size_t k = 0; k < 7; ++k) {
      run.worst_drift_error_ppm =
          std::max(run.worst_drift_error_ppm, std::abs(clocks[k].drift_ppm() - last_true_drift[k]));
      run.step_resets += clocks[k].step_resets();
    }
  }
  return run;
}

void print(const char* what, const PooledRun& r) {
  std::printf("%s: rms 2-3 s %.1f us, rms after 2 s %.1f us (max %.1f), ", what,
              r.first_second_after_settle.rms() * 1e-3, r.after_settle.rms() * 1e-3, r.after_settle.max_abs * 1e-3);
  if (r.late.n > 0) std::printf("rms after 10 s %.1f us, ", r.late.rms() * 1e-3);
  std::printf("worst drift error %.2f ppm, true error / reported tau %.2f\n", r.worst_drift_error_ppm,
              r.after_settle.rms() / r.reported_tau.rms());
}

// The reported timing sigma is honest: the rms of the true error over that of tau, from 2 s on,
// within 0.8-1.3 whatever the rate and the latency's shape. At 1 kHz with flat 0.1-5 ms
// latencies a node's frames queue behind its own late ones, which the plain mean of the bin
// minima mistook for a denser floor (tau 1.7x short on the real flights); log-uniform latencies
// (most frames fast) are the shape a lightly loaded bus gives. Not here: a drift that wanders
// fast (FollowsDriftOverTenMinutes prints its ratio) bends the window's straight line, which
// the posterior does not know about (docs/alignment.md, "Why 2 s is enough").
TEST(NodeClock, ReportedTimingSigmaMatchesItsTrueErrorAtEveryRate) {
  test::LatencyModel log_uniform;
  log_uniform.shape = test::LatencyShape::kLogUniform;
  struct Case {
    const char* what;
    PooledRun run;
  };
  const Case cases[] = {
      {"100 Hz flat", run_nodes(100.0, 51, 3, 20.0)},
      {"200 Hz flat", run_nodes(200.0, 54, 3, 20.0)},
      {"1 kHz flat", run_nodes(1000.0, 57, 3, 20.0)},
      {"100 Hz log-uniform", run_nodes(100.0, 61, 3, 20.0, log_uniform)},
      {"1 kHz log-uniform", run_nodes(1000.0, 64, 3, 20.0, log_uniform)},
  };
  for (const Case& c : cases) {
    print(c.what, c.run);
    const double ratio = c.run.after_settle.rms() / c.run.reported_tau.rms();
    EXPECT_GE(ratio, 0.8) << c.what;
    EXPECT_LE(ratio, 1.3) << c.what;
  }
}

// Flat 0.1-5 ms latency (protocol.md's typical range, the least informative shape) with 1 %
// of frames delayed up to 30 ms more. Pooled over 7 nodes x 6 seeds.
TEST(NodeClock, ConvergesWithin2sAt100Hz) {
  const PooledRun r = run_nodes(100.0, 1, 6, 12.0);
  print("100 Hz", r);
  EXPECT_LE(r.after_settle.rms(), 50'000.0);
  // Honest bound for the hardest second: one second after settling the estimate rests on
  // 200-300 samples, of which only a handful have a latency within 50 us of the floor.
  EXPECT_LE(r.first_second_after_settle.rms(), 80'000.0);
  EXPECT_LE(r.late.rms(), 30'000.0);
  EXPECT_LE(r.worst_drift_error_ppm, 10.0);
  EXPECT_EQ(r.step_resets, 0U);
}

// At 1 kHz a node's frames cannot overtake each other, so after a 5 ms delay the next four
// frames queue behind it: near-floor latencies are rarer than at 100 Hz (docs/alignment.md
// works the numbers), and convergence takes longer in the first seconds.
TEST(NodeClock, ConvergesAt1kHz) {
  const PooledRun r = run_nodes(1000.0, 11, 3, 20.0);
  print("1 kHz", r);
  EXPECT_LE(r.after_settle.rms(), 50'000.0);
  EXPECT_LE(r.first_second_after_settle.rms(), 150'000.0);
  EXPECT_LE(r.late.rms(), 35'000.0);
  EXPECT_LE(r.worst_drift_error_ppm, 5.0);
}

// With latencies concentrated near the floor (log-uniform over 0.1-5 ms, closer to what a
// lightly loaded bus gives) 2 s are ample at either rate.
TEST(NodeClock, ConvergesWithin2sWithTypicalLatencies) {
  test::LatencyModel latency;
  latency.shape = test::LatencyShape::kLogUniform;
  const PooledRun slow = run_nodes(100.0, 21, 3, 6.0, latency);
  const PooledRun fast = run_nodes(1000.0, 31, 3, 6.0, latency);
  print("100 Hz log-uniform", slow);
  print("1 kHz log-uniform", fast);
  EXPECT_LE(slow.first_second_after_settle.rms(), 50'000.0);
  EXPECT_LE(fast.first_second_after_settle.rms(), 50'000.0);
}

// Ten minutes with the drift wandering +/-10 ppm over a 5-minute period on top of the fixed
// part (0.2 ppm/s at most, a crystal warming fast): the window follows it.
TEST(NodeClock, FollowsDriftOverTenMinutes) {
  const PooledRun r = run_nodes(100.0, 41, 1, 600.0, {}, 10.0);
  print("100 Hz, 10 min, wandering drift", r);
  EXPECT_LE(r.late.rms(), 30'000.0);
  EXPECT_LE(r.late.max_abs, 150'000.0);
  // A straight-line fit over the 32 s window reports the window's mean rate: it lags a
  // changing drift by (rate of change) x 16 s = 3.4 ppm at the fastest; the line still
  // meets the newest points, which is what the timing error above measures.
  EXPECT_LE(r.worst_drift_error_ppm, 6.0);
  EXPECT_EQ(r.step_resets, 0U);
}

TEST(NodeClock, MapsExactlyWithoutLatencyJitter) {
  NodeClockConfig config;
  NodeClock clock(config);
  // Host runs 50 ppm fast against the node (node slow by ~50 ppm), constant latency = floor.
  const std::int64_t offset_ns = kHostStart_ns;
  for (std::int64_t x = 0; x <= 5'000'000; x += 10'000) {
    const std::int64_t instant = offset_ns + x * 1000 + x / 20;
    clock.observe(x, instant + config.min_receive_latency_ns);
  }
  ASSERT_TRUE(clock.settled());
  EXPECT_NEAR(static_cast<double>(clock.host_time_ns(5'000'000) - (offset_ns + 5'000'000'000 + 250'000)), 0.0, 10.0);
  EXPECT_NEAR(clock.drift_ppm(), -50.0 / 1.00005, 0.05);
}

TEST(NodeClock, HostClockStepBackResetsTheModel) {
  NodeClock clock;
  std::int64_t x = 0;
  for (; x < 3'000'000; x += 10'000) clock.observe(x, kHostStart_ns + x * 1000 + 200'000);
  ASSERT_TRUE(clock.settled());
  // CLOCK_REALTIME stepped back by 1 s: the next point lies far below the envelope.
  EXPECT_EQ(clock.observe(x, kHostStart_ns - kSecond_ns + x * 1000 + 200'000), NodeClock::Observation::kStepReset);
  EXPECT_EQ(clock.step_resets(), 1U);
  EXPECT_FALSE(clock.settled());
  EXPECT_NEAR(static_cast<double>(clock.host_time_ns(x) - (kHostStart_ns - kSecond_ns + x * 1000)), 0.0, 5e6);
}

TEST(NodeClock, HostClockStepForwardResetsWithinThreeBins) {
  NodeClock clock;
  std::int64_t x = 0;
  for (; x < 3'000'000; x += 10'000) clock.observe(x, kHostStart_ns + x * 1000 + 200'000);
  bool reset = false;
  for (; x < 4'000'000 && !reset; x += 10'000) {
    reset = clock.observe(x, kHostStart_ns + 5 * kSecond_ns + x * 1000 + 200'000) == NodeClock::Observation::kStepReset;
  }
  EXPECT_TRUE(reset);
  EXPECT_NEAR(static_cast<double>(clock.host_time_ns(x) - (kHostStart_ns + 5 * kSecond_ns + x * 1000)), 0.0, 5e6);
}

TEST(NodeClock, ResetForgetsTheOldClock) {
  NodeClock clock;
  for (std::int64_t x = 0; x < 3'000'000; x += 10'000) clock.observe(x, kHostStart_ns + x * 1000 + 200'000);
  clock.reset();
  EXPECT_FALSE(clock.has_estimate());
  clock.observe(500, kHostStart_ns + 7 * kSecond_ns);
  EXPECT_TRUE(clock.has_estimate());
  EXPECT_NEAR(static_cast<double>(clock.host_time_ns(500) - (kHostStart_ns + 7 * kSecond_ns)), 0.0, 5e6);
}

// The aligner's forward-step threshold for 100 Hz (EpochAligner::clock_config_for: what the
// epochs can wait, at least 20 ms).
NodeClockConfig aligner_like_clock() {
  NodeClockConfig config;
  config.step_forward_ns = 40'000'000;
  return config;
}

// Feeds 5 s of on-time samples at 100 Hz (200 us latency), then `delayed_us` of node time
// whose frames arrive as `arrival(x)` says, then on-time samples to 12 s; returns the worst
// mapping error of the last 2 s and whether the model restarted.
struct DelayedRun {
  std::uint64_t step_resets = 0;
  double worst_error_ns = 0.0;
  bool settled = false;
};
template <typename Arrival>
DelayedRun run_delayed(std::int64_t delayed_us, Arrival arrival, std::int64_t path_after_ns = 0) {
  NodeClock clock(aligner_like_clock());
  DelayedRun run;
  std::int64_t x = 0;
  for (; x < 5'000'000; x += 10'000) clock.observe(x, kHostStart_ns + x * 1000 + 200'000);
  for (; x < 5'000'000 + delayed_us; x += 10'000) clock.observe(x, arrival(x));
  for (; x < 12'000'000; x += 10'000) {
    clock.observe(x, kHostStart_ns + x * 1000 + 200'000 + path_after_ns);
    if (x >= 10'000'000) {
      const double truth = static_cast<double>(kHostStart_ns + x * 1000 + path_after_ns);
      run.worst_error_ns = std::max(run.worst_error_ns, std::abs(static_cast<double>(clock.host_time_ns(x)) - truth));
    }
  }
  run.step_resets = clock.step_resets();
  run.settled = clock.settled();
  return run;
}

TEST(NodeClock, AStallOfTheSenderIsNotAClockStep) {
  // The sender (or the host) stalls for 0.6 s, two whole bins, and then sends the backlog at
  // once: every frame of the stall arrives at its end, the last ones on time.
  constexpr std::int64_t kStall_us = 600'000;
  const auto burst = [](std::int64_t x) {
    return kHostStart_ns + (5'000'000 + kStall_us) * 1000 + (x - 5'000'000) * 10;
  };
  const DelayedRun run = run_delayed(kStall_us, burst);
  EXPECT_EQ(run.step_resets, 0U);
  EXPECT_TRUE(run.settled);
  EXPECT_LT(run.worst_error_ns, 300'000.0);
}

TEST(NodeClock, ASlowerPathRestartsTheModelWithinABinOrThree) {
  // From 5 s on every frame takes 200 ms longer (a reconnect through a buffering adapter): the
  // model restarts after kClockStepForwardBins late bins and then maps the new path.
  constexpr std::int64_t kSlower_ns = 200'000'000;
  const auto slower = [](std::int64_t x) { return kHostStart_ns + x * 1000 + 200'000 + kSlower_ns; };
  const DelayedRun run = run_delayed(1'000'000, slower, kSlower_ns);
  EXPECT_EQ(run.step_resets, 1U);
  EXPECT_TRUE(run.settled);
  EXPECT_LT(run.worst_error_ns, 300'000.0);
}

}  // namespace
}  // namespace rimu::drivers::alignment
