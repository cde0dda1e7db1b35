// The alignment uncertainty the aligner reports is calibrated: over simulated nodes with known
// truth, white noise and the least informative latencies (flat 0.1-5 ms), the aligned value's
// error divided by sqrt(alignment_sigma^2 + (sigma_node * noise_gain)^2) has rms near 1 at
// rest, in smooth motion and in a fast manoeuvre; at rest alignment_sigma is near 0. And
// epoch times never go back while one node's frames come in seconds late.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>
#include <random>
#include <vector>

#include "drivers/alignment/epoch_aligner.hpp"
#include "tests/alignment/simulated_nodes.hpp"

namespace rimu::drivers::alignment {
namespace {

constexpr std::int64_t kCalibrationStart_ns = 1'700'000'000'000'000'000;
constexpr std::int64_t kOneSecond_ns = 1'000'000'000;
constexpr double kNodeSigma_mps2 = 0.01;

struct Motion {
  const char* name;
  double amplitude_mps2;
  double min_frequency_hz;
  double max_frequency_hz;
};

struct Calibration {
  double z_rms = 0.0;
  double mean_alignment_sigma = 0.0;
  double max_alignment_sigma = 0.0;
  std::size_t epochs = 0;
};

// Seven nodes on a 100 Hz (or `rate_hz`) bus, each a sinusoid of the motion's amplitude and a
// frequency within its range; `seconds` of them, node-epochs counted from 3 s on (the clock
// models settled).
Calibration calibrate(const Motion& m, double rate_hz, double seconds, std::uint64_t seed) {
  std::vector<test::SimulatedNodeSpec> specs = test::SimulatedBus::random_nodes(7, seed);
  std::mt19937_64 rng(seed * 7919 + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (auto& s : specs) {
    s.amplitude_mps2 = m.amplitude_mps2;
    s.frequency_hz = m.min_frequency_hz + (m.max_frequency_hz - m.min_frequency_hz) * unit(rng);
  }
  test::SimulatedBus bus(specs, rate_hz, {}, seed * 104729 + 3, kCalibrationStart_ns);
  AlignerConfig config;
  config.sample_rate_hz = rate_hz;
  config.epoch_rate_hz = rate_hz;
  EpochAligner aligner(config);
  std::normal_distribution<double> noise(0.0, kNodeSigma_mps2);
  const std::int64_t end_ns = kCalibrationStart_ns + static_cast<std::int64_t>(seconds * 1e9);
  double z2 = 0.0;
  double sigma_sum = 0.0;
  Calibration c;
  for (;;) {
    test::SimulatedSample s = bus.next();
    if (s.sample.host_time_ns > end_ns) break;
    s.sample.specific_force_mps2 += noise(rng);
    aligner.push(s.sample);
    aligner.poll(s.sample.host_time_ns, [&](const AlignedEpoch& e) {
      if (e.host_time_ns < kCalibrationStart_ns + 3 * kOneSecond_ns) return;
      for (int k = 0; k < e.node_count; ++k) {
        const NodeEpoch& n = e.nodes[static_cast<std::size_t>(k)];
        if (n.state != NodeEpochState::kFresh || !n.has_value) continue;
        const double truth = bus.true_value(k + 1, e.host_time_ns);
        const double noise_sd = kNodeSigma_mps2 * n.noise_gain;
        const double total = std::sqrt(n.alignment_sigma_mps2 * n.alignment_sigma_mps2 + noise_sd * noise_sd);
        const double z = (n.specific_force_mps2 - truth) / total;
        z2 += z * z;
        sigma_sum += n.alignment_sigma_mps2;
        c.max_alignment_sigma = std::max(c.max_alignment_sigma, n.alignment_sigma_mps2);
        ++c.epochs;
      }
    });
  }
  c.z_rms = std::sqrt(z2 / static_cast<double>(c.epochs));
  c.mean_alignment_sigma = sigma_sum / static_cast<double>(c.epochs);
  return c;
}

Calibration calibrate_over_seeds(const Motion& m, double rate_hz, double seconds) {
  Calibration all;
  double z2 = 0.0;
  double sigma_sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Calibration c = calibrate(m, rate_hz, seconds, seed);
    z2 += c.z_rms * c.z_rms * static_cast<double>(c.epochs);
    sigma_sum += c.mean_alignment_sigma * static_cast<double>(c.epochs);
    all.max_alignment_sigma = std::max(all.max_alignment_sigma, c.max_alignment_sigma);
    all.epochs += c.epochs;
  }
  all.z_rms = std::sqrt(z2 / static_cast<double>(all.epochs));
  all.mean_alignment_sigma = sigma_sum / static_cast<double>(all.epochs);
  std::printf("%-16s %6.0f Hz: z rms %.3f over %zu node-epochs, alignment sigma mean %.2e max %.2e m/s^2\n", m.name,
              rate_hz, all.z_rms, all.epochs, all.mean_alignment_sigma, all.max_alignment_sigma);
  return all;
}

// With 3 x 7 x 9 s of node-epochs, the z rms of a calibrated sigma lies within a few percent
// of 1; the band also admits the model's own approximations (docs/alignment.md).
constexpr double kLowestZRms = 0.9;
constexpr double kHighestZRms = 1.2;

TEST(AlignmentUncertainty, AtRestItIsNearZeroAndTheErrorIsTheNodeNoise) {
  const Calibration c = calibrate_over_seeds({"at rest", 0.0, 1.0, 1.0}, 100.0, 12.0);
  EXPECT_GT(c.z_rms, kLowestZRms);
  EXPECT_LT(c.z_rms, kHighestZRms);
  EXPECT_LT(c.mean_alignment_sigma, 0.05 * kNodeSigma_mps2);
}

TEST(AlignmentUncertainty, IsCalibratedInSmoothMotion) {
  const Calibration c = calibrate_over_seeds({"smooth motion", 1.0, 0.5, 2.0}, 100.0, 12.0);
  EXPECT_GT(c.z_rms, kLowestZRms);
  EXPECT_LT(c.z_rms, kHighestZRms);
}

TEST(AlignmentUncertainty, IsCalibratedInAFastManoeuvre) {
  // 3 m/s^2 at 6-9 Hz: jerk to 170 m/s^3, both the timing and the interpolation term are of
  // the node's sigma.
  const Calibration c = calibrate_over_seeds({"fast manoeuvre", 3.0, 6.0, 9.0}, 100.0, 12.0);
  EXPECT_GT(c.z_rms, kLowestZRms);
  EXPECT_LT(c.z_rms, kHighestZRms);
  EXPECT_GT(c.mean_alignment_sigma, 0.2 * kNodeSigma_mps2);
}

TEST(AlignmentUncertainty, IsCalibratedInAFastManoeuvreAt1kHz) {
  const Calibration c = calibrate_over_seeds({"fast manoeuvre", 3.0, 20.0, 30.0}, 1000.0, 6.0);
  EXPECT_GT(c.z_rms, kLowestZRms);
  EXPECT_LT(c.z_rms, kHighestZRms);
}

// A stuck node repeats one value; the health engine's flat-line check compares values for
// equality, so the cubic's weights (which sum to 1 only to rounding) must not blur it.
TEST(AlignmentUncertainty, EqualSamplesInterpolateToExactlyTheirValue) {
  LocalSamples s;
  s.count = kLocalSamples;
  for (int i = 0; i < s.count; ++i) {
    s.time_s[static_cast<std::size_t>(i)] = (static_cast<double>(i - (s.count - 2)) - 0.37) * 0.01;
    s.value_mps2[static_cast<std::size_t>(i)] = 5.663781;
  }
  for (const Interpolant kind : {Interpolant::kLinear, Interpolant::kCubic}) {
    const Interpolation r = interpolate(s, kind, 0.01, kNodeSigma_mps2);
    EXPECT_EQ(r.value_mps2, 5.663781);
    EXPECT_EQ(r.error_sigma_mps2, 0.0);
    EXPECT_EQ(r.slope_mps3, 0.0);
  }
}

// Issue 14.7: a node whose frames reach the daemon seconds after the others (a serial node
// behind a buffering adapter, a reader that stalled) carries receive times seconds in the
// past. Driven as the pipeline drives the aligner (poll just before and at each frame's own
// time), such a time looked like the host clock stepping back: the grid resynchronised to
// it and epochs, and with them HEALTH times, went back by seconds, then skipped forward.
TEST(AlignmentUncertainty, EpochTimesNeverGoBackWhileANodeLagsSecondsBehind) {
  test::SimulatedBus bus(test::SimulatedBus::random_nodes(7, 5), 100.0, {}, 77, kCalibrationStart_ns);
  EpochAligner aligner{AlignerConfig{}};
  std::optional<std::int64_t> last_epoch_ns;
  std::size_t epochs = 0;
  const auto on_epoch = [&](const AlignedEpoch& e) {
    if (last_epoch_ns) {
      ASSERT_GT(e.host_time_ns, *last_epoch_ns) << "epoch " << e.index;
    }
    last_epoch_ns = e.host_time_ns;
    ++epochs;
  };
  const auto deliver = [&](const NodeSample& s) {
    aligner.poll(s.host_time_ns - 1, on_epoch);
    aligner.push(s);
    aligner.poll(s.host_time_ns, on_epoch);
  };
  std::deque<NodeSample> lagging;  // node 7's frames, held back
  const std::int64_t lag_ns = 3 * kOneSecond_ns;
  const std::int64_t end_ns = kCalibrationStart_ns + 20 * kOneSecond_ns;
  for (;;) {
    const test::SimulatedSample s = bus.next();
    if (s.sample.host_time_ns > end_ns) break;
    // From 5 s on, node 7's frames are read lag_ns after the kernel stamped them.
    if (s.sample.node == 7 && s.sample.host_time_ns > kCalibrationStart_ns + 5 * kOneSecond_ns) {
      lagging.push_back(s.sample);
    } else {
      deliver(s.sample);
    }
    while (!lagging.empty() && lagging.front().host_time_ns + lag_ns <= s.sample.host_time_ns) {
      deliver(lagging.front());
      lagging.pop_front();
    }
  }
  EXPECT_EQ(aligner.stats().grid_resyncs, 0U);
  EXPECT_GT(epochs, 1900U);
  // The lagging node is missing, not wrong, and the others carry on.
  EXPECT_GT(aligner.node_stats(7).missing_epochs + aligner.node_stats(7).stale_epochs, 1000U);
  EXPECT_GT(aligner.node_stats(1).fresh_epochs, 1900U);
}

}  // namespace
}  // namespace rimu::drivers::alignment
