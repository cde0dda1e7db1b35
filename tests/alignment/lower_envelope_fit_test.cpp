// fit_lower_envelope against its definition: the highest line at the anchor under every point.

#include "drivers/alignment/lower_envelope_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace rimu::drivers::alignment {
namespace {

EnvelopeLine fit(const std::vector<EnvelopePoint>& pts, double anchor, double max_slope = 1e9, double preferred = 0.0) {
  std::vector<EnvelopePoint> scratch(pts.size());
  return fit_lower_envelope(pts, anchor, max_slope, preferred, scratch);
}

double line_at(const EnvelopeLine& l, double anchor, double x) { return l.height + l.slope * (x - anchor); }

TEST(LowerEnvelopeFit, RecoversAnExactLine) {
  std::vector<EnvelopePoint> pts;
  pts.reserve(20);
  for (int i = 0; i < 20; ++i) pts.push_back({i * 1.0, 3.0 - 0.25 * i});
  const EnvelopeLine l = fit(pts, 9.5);
  EXPECT_NEAR(l.slope, -0.25, 1e-12);
  EXPECT_NEAR(line_at(l, 9.5, 0.0), 3.0, 1e-12);
}

TEST(LowerEnvelopeFit, MatchesBruteForceOverAllPairs) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> excess(0.0, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<EnvelopePoint> pts;
    const int n = 2 + trial % 40;
    pts.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) pts.push_back({i * 0.7 + 0.01 * trial, 0.3 * i + excess(rng)});
    const double anchor = 0.5 * (pts.front().x + pts.back().x);
    const EnvelopeLine l = fit(pts, anchor);
    // Brute force: every line through two points that stays under all points.
    double best = -1e300;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (std::size_t j = i + 1; j < pts.size(); ++j) {
        const double s = (pts[j].y - pts[i].y) / (pts[j].x - pts[i].x);
        const double h = pts[i].y + s * (anchor - pts[i].x);
        bool under = true;
        for (const auto& p : pts) under = under && p.y >= h + s * (p.x - anchor) - 1e-9;
        if (under) best = std::max(best, h);
      }
    }
    EXPECT_NEAR(l.height, best, 1e-9) << "trial " << trial;
    for (const auto& p : pts) EXPECT_GE(p.y, line_at(l, anchor, p.x) - 1e-9) << "trial " << trial;
  }
}

TEST(LowerEnvelopeFit, ClampsTheSlopeAndStaysUnderThePoints) {
  const std::vector<EnvelopePoint> pts{{0.0, 0.0}, {1.0, 10.0}};
  const EnvelopeLine l = fit(pts, 0.5, 2.0);
  EXPECT_DOUBLE_EQ(l.slope, 2.0);
  EXPECT_DOUBLE_EQ(line_at(l, 0.5, 0.0), 0.0);  // touches the lower point
  EXPECT_LE(line_at(l, 0.5, 1.0), 10.0);
}

TEST(LowerEnvelopeFit, SinglePointTakesThePreferredSlope) {
  const std::vector<EnvelopePoint> pts{{4.0, 7.0}};
  const EnvelopeLine l = fit(pts, 4.0, 1.0, 0.125);
  EXPECT_DOUBLE_EQ(l.slope, 0.125);
  EXPECT_DOUBLE_EQ(l.height, 7.0);
}

TEST(LowerEnvelopeFit, OnAVertexPrefersTheSlopeNearestThePrior) {
  // Hull vertex at x = 1 between edges of slope -1 and +1: any slope in [-1, 1] is optimal.
  const std::vector<EnvelopePoint> pts{{0.0, 1.0}, {1.0, 0.0}, {2.0, 1.0}};
  EXPECT_DOUBLE_EQ(fit(pts, 1.0, 10.0, 0.3).slope, 0.3);
  EXPECT_DOUBLE_EQ(fit(pts, 1.0, 10.0, 5.0).slope, 1.0);
  EXPECT_DOUBLE_EQ(fit(pts, 1.0, 10.0, 0.3).height, 0.0);
}

// The reason NodeClock uses the posterior mean: at the newest point (where the aligner needs
// the estimate) it beats the LP line, which extrapolates the slope of whichever two hull
// vertices straddle the window's middle. 2.5 s at 100 Hz with latencies flat over 4.9 ms;
// the "oracle" knows the true slope and takes the lowest point: no estimator does better.
TEST(LowerEnvelopeFit, PosteriorMeanBeatsTheLinearProgramAtTheNewestPoint) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> excess(0.0, 4.9e6);  // ns
  const double true_slope = -0.05;                            // ns per us: 50 ppm
  double lp_sq = 0.0, posterior_sq = 0.0, oracle_sq = 0.0;
  const int trials = 300;
  std::vector<EnvelopePoint> pts(250), scratch(250);
  for (int trial = 0; trial < trials; ++trial) {
    double oracle = 1e300;
    double mean_x = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double x = static_cast<double>(i) * 10'000.0 - 2'490'000.0;  // newest at x = 0
      pts[i] = {x, true_slope * x + excess(rng)};
      oracle = std::min(oracle, pts[i].y - true_slope * x);
      mean_x += x;
    }
    mean_x /= static_cast<double>(pts.size());
    const EnvelopeLine lp = fit_lower_envelope(pts, mean_x, 0.2, 0.0, scratch);
    const auto hull = lower_hull(pts, scratch);
    const EnvelopeLine pm = posterior_mean_line(hull, mean_x, 250.0, 4.9e6, 0.2);
    const double lp_err = lp.height + lp.slope * (0.0 - mean_x);
    const double pm_err = pm.height + pm.slope * (0.0 - mean_x);
    lp_sq += lp_err * lp_err;
    posterior_sq += pm_err * pm_err;
    oracle_sq += oracle * oracle;
  }
  const double lp_rms = std::sqrt(lp_sq / trials) * 1e-3;
  const double pm_rms = std::sqrt(posterior_sq / trials) * 1e-3;
  const double oracle_rms = std::sqrt(oracle_sq / trials) * 1e-3;
  std::printf("error at the newest point, rms: LP %.1f us, posterior mean %.1f us, oracle %.1f us\n", lp_rms, pm_rms,
              oracle_rms);
  EXPECT_LT(pm_rms, 0.85 * lp_rms);
  EXPECT_GT(pm_rms, oracle_rms);
}

TEST(LowerEnvelopeFit, PosteriorMeanStaysFiniteAtExtremes) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> excess(0.0, 1e9);
  for (const double scale : {1e-6, 1.0, 1e3, 1e9, 1e15}) {
    for (const double count : {1.0, 2.0, 1e3, 1e7}) {
      std::vector<EnvelopePoint> pts;
      pts.reserve(100);
      for (int i = 0; i < 100; ++i) pts.push_back({i * 3.2e5 - 3.2e7, excess(rng)});
      std::vector<EnvelopePoint> scratch(pts.size());
      const auto hull = lower_hull(pts, scratch);
      const EnvelopeLine l = posterior_mean_line(hull, -1.6e7, count, scale, 0.2);
      EXPECT_TRUE(std::isfinite(l.height) && std::isfinite(l.slope)) << scale << " " << count;
      EXPECT_LE(std::abs(l.slope), 0.2);
    }
  }
}

TEST(LowerEnvelopeFit, PosteriorMeanOfASinglePointSubtractsTheMeanExcess) {
  const std::vector<EnvelopePoint> pts{{0.0, 100.0}};
  const EnvelopeLine l = posterior_mean_line(pts, 0.0, 1.0, 30.0, 0.5);
  EXPECT_DOUBLE_EQ(l.slope, 0.0);  // flat prior, symmetric
  EXPECT_NEAR(l.height, 70.0, 1e-9);
}

TEST(LowerEnvelopeFit, PosteriorMeanConvergesToAnExactLine) {
  std::vector<EnvelopePoint> pts;
  pts.reserve(1000);
  for (int i = 0; i < 1000; ++i) pts.push_back({i * 10.0, 5.0 + 0.01 * i * 10.0});
  std::vector<EnvelopePoint> scratch(pts.size());
  const auto hull = lower_hull(pts, scratch);
  const EnvelopeLine l = posterior_mean_line(hull, 4995.0, 1000.0, 1e-3, 0.5);
  EXPECT_NEAR(l.slope, 0.01, 1e-9);
  EXPECT_NEAR(l.height, 5.0 + 49.95, 1e-5);
}

}  // namespace
}  // namespace rimu::drivers::alignment
