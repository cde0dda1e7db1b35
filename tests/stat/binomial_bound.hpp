#pragma once
// One-sided binomial tests for the CI guards of the headline claims (issue 15 item 3): a
// Monte Carlo row fails only when its count is below (or, for a rate that must stay small,
// above) its goal by more than Monte Carlo error allows at the row's trial count. The test is
// the Clopper-Pearson bound (Boost.Math), so its false-fail probability at a true rate equal
// to the goal is at most `alpha`, whatever the trial count; what the trial count buys is power.

#include <cstdint>

namespace rimu::stat {

// "At least `goal` of the trials succeed": fails when the one-sided upper Clopper-Pearson
// bound on the success probability, at confidence 1 - alpha, lies below the goal.
struct AtLeastTest {
  double goal = 0.0;
  double alpha = 0.0;
};

// "At most `goal` of the trials (or epochs) show the event": fails when the one-sided lower
// Clopper-Pearson bound lies above the goal.
struct AtMostTest {
  double goal = 0.0;
  double alpha = 0.0;
};

struct BinomialVerdict {
  bool passes = false;
  double bound = 0.0;  // the Clopper-Pearson bound the goal was compared with
  // The count at which the test starts failing (at or below it for AtLeastTest, at or above
  // it for AtMostTest), the exact false-fail probability at the goal that it gives, and the
  // probability of failing when the true rate is `alternative`.
  std::int64_t failing_count = 0;
  double false_fail_probability = 0.0;
  double alternative = 0.0;
  double power = 0.0;
};

// `alternative`: a true rate the guard should catch (below the goal for AtLeastTest, above
// it for AtMostTest). Throws std::invalid_argument for counts or rates out of range.
BinomialVerdict judge(const AtLeastTest& test, std::int64_t successes, std::int64_t trials, double alternative);
BinomialVerdict judge(const AtMostTest& test, std::int64_t events, std::int64_t trials, double alternative);

// The one-sided Clopper-Pearson upper bound on a rate after `events` in `trials`, at
// `confidence` (3.0 / trials for 0 events at 95 %, near enough).
double upper_bound(std::int64_t events, std::int64_t trials, double confidence);

}  // namespace rimu::stat
