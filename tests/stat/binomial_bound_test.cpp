#include "tests/stat/binomial_bound.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace rimu::stat {
namespace {

// No event in n trials: the one-sided 95 % bound is 1 - 0.05^(1/n), the "3 / n" rule.
TEST(BinomialBound, NoEventGivesTheRuleOfThree) {
  const double exact = 1.0 - std::pow(0.05, 1.0 / 3e7);
  EXPECT_NEAR(upper_bound(0, 30'000'000, 0.95), exact, 1e-12);
  EXPECT_NEAR(upper_bound(0, 30'000'000, 0.95) * 3e7, 3.0, 0.01);
}

// Known Clopper-Pearson values: 5 events in 400,000 at 95 % is chi-square(0.95, 12) / 2 / n.
TEST(BinomialBound, MatchesTheChiSquareFormOfClopperPearson) {
  EXPECT_NEAR(upper_bound(5, 400'000, 0.95), 21.0261 / 2.0 / 400'000, 1e-9);
}

// The guard fails at the count where the tail at the goal drops below alpha, and not one
// count earlier: its false-fail probability is at most alpha, and as close to it as the
// discrete counts allow.
TEST(BinomialBound, AtLeastFailsExactlyBelowItsCriticalCount) {
  const AtLeastTest test{0.995, 1e-3};
  const BinomialVerdict at_critical = judge(test, 5951, 6000, 0.99);
  EXPECT_FALSE(at_critical.passes);
  EXPECT_EQ(at_critical.failing_count, 5951);
  EXPECT_LE(at_critical.false_fail_probability, 1e-3);
  EXPECT_GT(at_critical.false_fail_probability, 5e-4);
  EXPECT_TRUE(judge(test, 5952, 6000, 0.99).passes);
  EXPECT_NEAR(at_critical.power, 0.936, 0.001);
}

TEST(BinomialBound, AtMostFailsAtAndAboveItsCriticalCount) {
  const AtMostTest test{1e-7, 1e-3};
  EXPECT_TRUE(judge(test, 2, 1'000'000, 1e-6).passes);
  const BinomialVerdict three = judge(test, 3, 1'000'000, 1e-6);
  EXPECT_FALSE(three.passes);
  EXPECT_EQ(three.failing_count, 3);
  EXPECT_NEAR(three.false_fail_probability, 1.547e-4, 1e-6);  // P(Poisson(0.1) >= 3)
  EXPECT_NEAR(three.power, 0.0803, 1e-4);                     // P(Poisson(1) >= 3)
}

TEST(BinomialBound, RefusesWhatIsNotACountOrARate) {
  EXPECT_THROW(judge(AtLeastTest{0.9, 1e-3}, 11, 10, 0.8), std::invalid_argument);
  EXPECT_THROW(judge(AtLeastTest{1.0, 1e-3}, 5, 10, 0.8), std::invalid_argument);
  EXPECT_THROW(judge(AtMostTest{0.1, 0.0}, 1, 10, 0.2), std::invalid_argument);
  EXPECT_THROW(upper_bound(0, 0, 0.95), std::invalid_argument);
}

}  // namespace
}  // namespace rimu::stat
