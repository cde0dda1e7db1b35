// fit_lower_envelope against its definition: the highest line at the anchor under every point.

#include "drivers/alignment/lower_envelope_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace rimu::drivers::alignment {
namespace {

EnvelopeLine fit(const std::vector<EnvelopePoint>& pts, double anchor, double max_slope = 1e9,
                 double preferred = 0.0) {
  std::vector<EnvelopePoint> scratch(pts.size());
  return fit_lower_envelope(pts, anchor, max_slope, preferred, scratch);
}

double line_at(const EnvelopeLine& l, double anchor, double x) { return l.height + l.slope * (x - anchor); }

TEST(LowerEnvelopeFit, RecoversAnExactLine) {
  std::vector<EnvelopePoint> pts;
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

}  // namespace
}  // namespace rimu::drivers::alignment
