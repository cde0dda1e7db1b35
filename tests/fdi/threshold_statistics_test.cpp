// The thresholds are chi-square quantiles; these tests check that, on healthy Gaussian noise,
// each group really exceeds its threshold with the configured probability.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fdi/extended_parity_space.hpp"

namespace rimu::fdi {
namespace {

constexpr int kDraws = 100'000;

struct Exceedances {
  double all = 0;
  std::array<double, kMaxSensors> without{};
  std::array<double, kMaxPairs> without_pair{};
};

Exceedances exceedance_rates(const Geometry& g, const std::vector<double>& sigmas, double pfa, std::uint64_t seed) {
  EpsaSettings settings;
  settings.method = Method::epsa;
  settings.false_alarm_probability = pfa;
  ExtendedParitySpace engine(g, NoiseModel(sigmas), settings);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const int n = g.sensor_count();
  const Eigen::Vector3d x(1.0, -2.0, 9.81);
  std::vector<double> m(static_cast<std::size_t>(n));
  EpochResult r;
  Exceedances e;
  for (int draw = 0; draw < kDraws; ++draw) {
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      m[i] = g.axis(k).dot(x) + sigmas[i] * normal(rng);
    }
    engine.evaluate({m, SensorSet::first(n)}, r);
    e.all += r.fd_all > r.threshold_all;
    for (int k = 0; k < n; ++k)
      e.without[static_cast<std::size_t>(k)] += r.fd_without[static_cast<std::size_t>(k)] > r.threshold_without_one;
    for (int p = 0; p < n * (n - 1) / 2; ++p)
      e.without_pair[static_cast<std::size_t>(p)] += r.fd_without_pair[static_cast<std::size_t>(p)] >
                                                     r.threshold_without_two;
  }
  e.all /= kDraws;
  for (auto& v : e.without) v /= kDraws;
  for (auto& v : e.without_pair) v /= kDraws;
  return e;
}

// Five binomial standard errors: a correct threshold fails this about once in 10^6 checks.
double tolerance(double p) { return 5.0 * std::sqrt(p * (1.0 - p) / kDraws); }

TEST(ThresholdStatistics, EveryGroupFalseAlarmRateIsConfiguredProbability) {
  const Geometry g = Geometry::cone();
  const std::vector<double> sigmas(7, 0.01);
  for (double pfa : {0.01, 0.05}) {
    const Exceedances e = exceedance_rates(g, sigmas, pfa, 42);
    EXPECT_NEAR(e.all, pfa, tolerance(pfa));
    for (int k = 0; k < 7; ++k)
      EXPECT_NEAR(e.without[static_cast<std::size_t>(k)], pfa, tolerance(pfa)) << "without " << k + 1;
    for (int p = 0; p < 21; ++p)
      EXPECT_NEAR(e.without_pair[static_cast<std::size_t>(p)], pfa, tolerance(pfa)) << "pair " << p;
  }
}

TEST(ThresholdStatistics, HoldsWithUnequalSigmasThroughWhitening) {
  const Geometry g = Geometry::cone();
  const std::vector<double> sigmas = {0.01, 0.03, 0.01, 0.005, 0.02, 0.01, 0.1};
  const double pfa = 0.05;
  const Exceedances e = exceedance_rates(g, sigmas, pfa, 43);
  EXPECT_NEAR(e.all, pfa, tolerance(pfa));
  for (int k = 0; k < 7; ++k)
    EXPECT_NEAR(e.without[static_cast<std::size_t>(k)], pfa, tolerance(pfa)) << "without " << k + 1;
}

}  // namespace
}  // namespace rimu::fdi
