#include "tests/stat/binomial_bound.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <stdexcept>
#include <string>

namespace rimu::stat {
namespace {

using Binomial = boost::math::binomial_distribution<double>;

void check(std::int64_t count, std::int64_t trials, double goal, double alpha) {
  if (trials < 1 || count < 0 || count > trials) {
    throw std::invalid_argument("binomial test: count " + std::to_string(count) + " of " + std::to_string(trials) +
                                " trials is not a count");
  }
  if (!(goal > 0.0 && goal < 1.0) || !(alpha > 0.0 && alpha < 0.5)) {
    throw std::invalid_argument("binomial test: goal " + std::to_string(goal) + " must lie in (0, 1), alpha " +
                                std::to_string(alpha) + " in (0, 0.5)");
  }
}

// The largest k with P(X <= k | goal) < alpha (the test fails at or below it), -1 if none:
// the cdf rises with k, so a bisection over [0, trials] finds it.
std::int64_t lowest_failing_tail(const Binomial& at_goal, std::int64_t trials, double alpha) {
  std::int64_t low = -1;  // P(X <= low) < alpha holds (vacuously at -1)
  std::int64_t high = trials;
  if (boost::math::cdf(at_goal, static_cast<double>(trials)) < alpha) return trials;
  while (high - low > 1) {
    const std::int64_t mid = low + (high - low) / 2;
    (boost::math::cdf(at_goal, static_cast<double>(mid)) < alpha ? low : high) = mid;
  }
  return low;
}

}  // namespace

BinomialVerdict judge(const AtLeastTest& test, std::int64_t successes, std::int64_t trials, double alternative) {
  check(successes, trials, test.goal, test.alpha);
  const auto n = static_cast<double>(trials);
  BinomialVerdict v;
  v.bound = Binomial::find_upper_bound_on_p(n, static_cast<double>(successes), test.alpha);
  v.passes = v.bound >= test.goal;
  const Binomial at_goal(n, test.goal);
  v.failing_count = lowest_failing_tail(at_goal, trials, test.alpha);
  const auto k = static_cast<double>(v.failing_count);
  v.false_fail_probability = v.failing_count < 0 ? 0.0 : boost::math::cdf(at_goal, k);
  v.alternative = alternative;
  v.power = v.failing_count < 0 ? 0.0 : boost::math::cdf(Binomial(n, alternative), k);
  return v;
}

BinomialVerdict judge(const AtMostTest& test, std::int64_t events, std::int64_t trials, double alternative) {
  check(events, trials, test.goal, test.alpha);
  const auto n = static_cast<double>(trials);
  BinomialVerdict v;
  v.bound = Binomial::find_lower_bound_on_p(n, static_cast<double>(events), test.alpha);
  v.passes = v.bound <= test.goal;
  // P(X >= k) = P(X > k - 1) falls as k rises: the smallest k with it below alpha.
  const Binomial at_goal(n, test.goal);
  const auto at_or_above = [](const Binomial& d, std::int64_t k) {
    return k <= 0 ? 1.0 : boost::math::cdf(boost::math::complement(d, static_cast<double>(k - 1)));
  };
  std::int64_t low = 0;  // P(X >= low) >= alpha (at 0 it is 1)
  std::int64_t high = trials + 1;
  while (high - low > 1) {
    const std::int64_t mid = low + (high - low) / 2;
    (at_or_above(at_goal, mid) < test.alpha ? high : low) = mid;
  }
  v.failing_count = high;
  v.false_fail_probability = high > trials ? 0.0 : at_or_above(at_goal, high);
  v.alternative = alternative;
  v.power = high > trials ? 0.0 : at_or_above(Binomial(n, alternative), high);
  return v;
}

double upper_bound(std::int64_t events, std::int64_t trials, double confidence) {
  check(events, trials, 0.5, 1.0 - confidence);
  return Binomial::find_upper_bound_on_p(static_cast<double>(trials), static_cast<double>(events), 1.0 - confidence);
}

}  // namespace rimu::stat
