// rimu-mc online --healthy with the bias walk: an isolation is false only when the isolated
// sensor's walked bias is within the bias budget (the engine's bias_limit_mps2); one beyond
// it is a fault found and counted apart (docs/fdi.md section 4).

#include <gtest/gtest.h>

#include "tools/mc/online_experiment.hpp"

namespace rimu::mc {
namespace {

// A walk fast enough to pass the 0.03 m/s^2 budget within seconds of each stream.
OnlineSettings fast_walk() {
  OnlineSettings s;
  s.bias_walk_mps2_per_sqrt_s = 0.02;
  s.threads = 2;
  return s;
}

TEST(OnlineHealthy, ASensorWalkedBeyondTheBiasBudgetIsCountedApartFromFalseIsolations) {
  const HealthyRow row = run_online_healthy(fast_walk(), 80000);
  EXPECT_EQ(row.epochs, 80000);
  EXPECT_GT(row.out_of_spec_isolations, 0);
}

TEST(OnlineHealthy, WithABudgetNoWalkReachesEveryIsolationIsFalse) {
  OnlineSettings s = fast_walk();
  s.engine.bias_limit_mps2 = 1e3;
  const HealthyRow row = run_online_healthy(s, 80000);
  EXPECT_EQ(row.out_of_spec_isolations, 0);
  EXPECT_GT(row.false_isolations, 0) << "a walk of 0.02 m/s^2/sqrt(s) was expected to be isolated";
}

TEST(OnlineHealthy, WithoutAWalkNothingIsBeyondTheBudget) {
  OnlineSettings s;
  s.threads = 2;
  const HealthyRow row = run_online_healthy(s, 80000);
  EXPECT_EQ(row.out_of_spec_isolations, 0);
  EXPECT_EQ(row.false_isolations, 0);
}

}  // namespace
}  // namespace rimu::mc
