// The Allan deviation and the slope fit on series whose noise is known exactly (drawn here),
// white-box: the estimator's own confidence sets each tolerance.
#include "tools/cal/allan_deviation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace rimu::cal {
namespace {

std::vector<double> noise_series(std::size_t n, double rate_hz, double sigma, double walk_density, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::vector<double> s(n);
  double bias = 0.0;
  for (auto& v : s) {
    bias += walk_density * std::sqrt(1.0 / rate_hz) * gauss(rng);
    v = 9.80665 + bias + sigma * gauss(rng);
  }
  return s;
}

TEST(AllanDeviation, WhiteNoiseFallsAsOneOverRootTauFromSigmaAtOneSample) {
  const double rate = 100.0;
  const auto s = noise_series(60000, rate, 0.01, 0.0, 1);
  const auto curve = overlapping_allan_deviation(s, 1.0 / rate);
  ASSERT_GT(curve.size(), 30U);
  EXPECT_EQ(curve.front().cluster, 1U);
  EXPECT_LE(curve.back().cluster, 6000U);
  for (const auto& p : curve) {
    const double expected = 0.01 / std::sqrt(p.tau_s * rate);
    // 3 of the estimator's sigmas (its relative_error bounds the overlapping one's).
    EXPECT_NEAR(p.deviation / expected, 1.0, 3.0 * p.relative_error) << "tau " << p.tau_s;
  }
}

TEST(AllanDeviation, ClusterSizesAreDistinctAndLogSpaced) {
  const auto curve = overlapping_allan_deviation(std::vector<double>(1000, 1.0), 0.01);
  ASSERT_FALSE(curve.empty());
  for (std::size_t i = 1; i < curve.size(); ++i) EXPECT_GT(curve[i].cluster, curve[i - 1].cluster);
  EXPECT_EQ(curve.back().cluster, 100U);
}

TEST(AllanDeviation, TooShortASeriesGivesNoCurve) {
  EXPECT_TRUE(overlapping_allan_deviation(std::vector<double>(kMinSamples - 1, 1.0), 0.01).empty());
}

TEST(NoiseFit, WhiteNoiseSigmaWithinOnePercentAndNoRandomWalkClaimed) {
  const double rate = 200.0;
  const auto s = noise_series(120000, rate, 0.02, 0.0, 2);
  const auto curve = overlapping_allan_deviation(s, 1.0 / rate);
  const NoiseParameters p = fit_noise_parameters(curve, 1.0 / rate);
  EXPECT_NEAR(p.white_sigma / 0.02, 1.0, 0.01);
  EXPECT_NEAR(p.white_density, 0.02 / std::sqrt(rate), 0.01 * 0.02 / std::sqrt(rate));
  EXPECT_GT(p.white_points, 10U);
  EXPECT_FALSE(p.random_walk.resolved);
}

TEST(NoiseFit, RandomWalkAndTheMinimumItMakesWithWhiteNoise) {
  const double rate = 100.0, sigma = 0.01, k = 0.001;
  const auto s = noise_series(30000, rate, sigma, k, 3);
  const auto curve = overlapping_allan_deviation(s, 1.0 / rate);
  const NoiseParameters p = fit_noise_parameters(curve, 1.0 / rate);
  const double n = sigma / std::sqrt(rate);
  // sqrt(N^2/tau + K^2 tau/3) is least at tau = sqrt(3) N / K, where it is sqrt(2 N K / sqrt(3)).
  const double floor = std::sqrt(2.0 * n * k / std::sqrt(3.0));
  EXPECT_NEAR(p.white_sigma / sigma, 1.0, 0.03);
  ASSERT_TRUE(p.random_walk.resolved);
  EXPECT_NEAR(p.random_walk.value / k, 1.0, 0.35);
  ASSERT_TRUE(p.bias_instability.resolved);
  EXPECT_NEAR(p.bias_instability.value * kFlickerFloorFactor / floor, 1.0, 0.15);
  EXPECT_NEAR(std::log10(p.bias_instability_tau_s / (std::sqrt(3.0) * n / k)), 0.0, 0.3);
}

TEST(NoiseFit, AConstantRecordIsRefusedByName) {
  const auto curve = overlapping_allan_deviation(std::vector<double>(500, 9.8), 0.01);
  EXPECT_THROW(fit_noise_parameters(curve, 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace rimu::cal
