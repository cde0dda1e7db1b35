#include "tools/mc/trial_random.hpp"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

namespace rimu::mc {
namespace {

TEST(TrialRandom, SameSeedAndTrialGiveTheSameSequence) {
  TrialRandom a(42, 7);
  TrialRandom b(42, 7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
}

TEST(TrialRandom, NeighbouringTrialsAndSeedsDiffer) {
  TrialRandom base(42, 7);
  TrialRandom next_trial(42, 8);
  TrialRandom next_seed(43, 7);
  const std::uint64_t first = base.next();
  EXPECT_NE(first, next_trial.next());
  EXPECT_NE(first, next_seed.next());
}

TEST(TrialRandom, UniformStaysInTheHalfOpenUnitInterval) {
  TrialRandom r(1, 0);
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LE(u, 1.0);
  }
}

// 200,000 draws: the mean's standard error is 0.0022 and the variance's 0.0032; the bounds
// are five of them, so a correct generator fails about once in a million runs.
TEST(TrialRandom, GaussianHasZeroMeanAndUnitVariance) {
  constexpr int kDraws = 200000;
  double sum = 0.0;
  double sum_sq = 0.0;
  int beyond_three = 0;
  for (int trial = 0; trial < kDraws / 20; ++trial) {
    TrialRandom r(99, static_cast<std::uint64_t>(trial));
    for (int i = 0; i < 20; ++i) {
      const double g = r.gaussian();
      sum += g;
      sum_sq += g * g;
      if (std::abs(g) > 3.0) ++beyond_three;
    }
  }
  const double mean = sum / kDraws;
  const double variance = sum_sq / kDraws - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.011);
  EXPECT_NEAR(variance, 1.0, 0.016);
  // P(|Z| > 3) = 0.0027: 540 expected, standard deviation 23.
  EXPECT_NEAR(beyond_three, 540, 120);
}

// The first draws of one trial, recorded before the generator moved to tools/random: every
// figure rimu-mc prints is computed from these streams, so a change here changes them all.
TEST(TrialRandom, FirstDrawsOfAFixedSeedAndTrialArePinned) {
  TrialRandom r(42, 7);
  EXPECT_EQ(r.next(), 0x288439a8e1597adeULL);
  EXPECT_EQ(r.next(), 0x076f68cc322b2a29ULL);
  EXPECT_EQ(r.next(), 0x23fbf922f231f4ccULL);
  EXPECT_EQ(r.next(), 0x8841cc3abd0c844dULL);
  EXPECT_EQ(r.uniform(), 0x1.29c7ecc6c762fp-1);
  EXPECT_EQ(r.uniform(), 0x1.c10e96cab31a6p-1);
  EXPECT_EQ(r.uniform(), 0x1.5bc7b31c034ecp-3);
  EXPECT_EQ(r.gaussian(), 0x1.de3b692818806p+0);
  EXPECT_EQ(r.gaussian(), -0x1.f05b97ca4f101p+0);  // the spare of the pair
  EXPECT_EQ(r.gaussian(), -0x1.60f01b2c29fa3p-1);
  EXPECT_TRUE(r.coin());
  EXPECT_TRUE(r.coin());
  EXPECT_FALSE(r.coin());
  EXPECT_FALSE(r.coin());
  EXPECT_EQ(TrialRandom(0, 0).next(), 0xfb5405f7bd79c540ULL);
}

TEST(TrialRandom, CoinIsFair) {
  TrialRandom r(5, 0);
  int heads = 0;
  for (int i = 0; i < 100000; ++i) heads += r.coin() ? 1 : 0;
  EXPECT_NEAR(heads, 50000, 800);  // sd 158
}

}  // namespace
}  // namespace rimu::mc
