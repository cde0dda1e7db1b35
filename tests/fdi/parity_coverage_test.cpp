// fdi::check_parity_coverage and fdi::find_thin_epsa_group, black-box: what the daemon's
// loader asks before it accepts a geometry. And the typed setting of EPSA's refusal, whose
// group find_thin_epsa_group names.

#include "fdi/parity_coverage.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "fdi/configuration_error.hpp"
#include "fdi/extended_parity_space.hpp"

namespace rimu::fdi {
namespace {

using Axes = std::vector<std::array<double, 3>>;

Geometry geometry_of(const Axes& axes) { return Geometry::from_axes(axes); }

// n axes around the z axis at `elevation` (0: in the x-y plane), then `extra`.
Axes ring(int n, double elevation, const Axes& extra = {}) {
  Axes axes;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * k / n;
    axes.push_back({std::cos(t) * std::cos(elevation), std::sin(t) * std::cos(elevation), std::sin(elevation)});
  }
  axes.insert(axes.end(), extra.begin(), extra.end());
  return axes;
}

TEST(ParityCoverage, TheConesAreCoveredAndHaveNoThinGroup) {
  for (int n = 4; n <= 16; ++n) {
    const Geometry cone = Geometry::cone(n);
    EXPECT_TRUE(check_parity_coverage(cone).empty()) << n;
    EXPECT_FALSE(find_thin_epsa_group(cone, NoiseModel::uniform(n, 0.01)).has_value()) << n;
  }
}

TEST(ParityCoverage, SharedAxesAreNamedLaterSensorFirst) {
  const Geometry cone = Geometry::cone(7);
  Axes axes;
  for (int k = 0; k < 7; ++k) axes.push_back({cone.axis(k).x(), cone.axis(k).y(), cone.axis(k).z()});
  axes[4] = axes[1];                                  // 5 on 2's axis
  axes[6] = {-axes[0][0], -axes[0][1], -axes[0][2]};  // 7 opposite 1
  const std::vector<CoverageFinding> findings = check_parity_coverage(geometry_of(axes));
  ASSERT_EQ(findings.size(), 2U);
  EXPECT_EQ(findings[0].problem, CoverageProblem::same_axis);
  EXPECT_EQ(findings[0].sensor, 4);
  EXPECT_EQ(findings[0].other, 1);
  EXPECT_EQ(findings[1].problem, CoverageProblem::opposite_axis);
  EXPECT_EQ(findings[1].sensor, 6);
  EXPECT_EQ(findings[1].other, 0);
}

TEST(ParityCoverage, ASensorInNoParityRelationIsNamed) {
  // Only the z sensor leaves the plane: without it the others span two dimensions.
  const Axes axes = ring(3, 0.0, {{0.0, 0.0, 1.0}});
  const std::vector<CoverageFinding> findings = check_parity_coverage(geometry_of(axes));
  ASSERT_EQ(findings.size(), 1U);
  EXPECT_EQ(findings[0].problem, CoverageProblem::in_no_parity_relation);
  EXPECT_EQ(findings[0].sensor, 3);
  EXPECT_EQ(findings[0].other, -1);
}

TEST(ParityCoverage, AnAxisJustOffAnotherIsItsOwn) {
  const Geometry cone = Geometry::cone(7);
  Axes axes;
  for (int k = 0; k < 7; ++k) axes.push_back({cone.axis(k).x(), cone.axis(k).y(), cone.axis(k).z()});
  axes[4] = axes[1];
  axes[4][2] += 10.0 * kSharedAxisTolerance;
  EXPECT_TRUE(check_parity_coverage(geometry_of(axes)).empty());
}

TEST(ParityCoverage, TheThinEpsaGroupIsTheOneEpsaRefuses) {
  const auto refusal = [](const Geometry& g) -> std::optional<Setting> {
    try {
      (void)ExtendedParitySpace(g, NoiseModel::uniform(g.sensor_count(), 0.01), EpsaSettings{});
    } catch (const ConfigurationError& e) {
      return e.setting();
    }
    return std::nullopt;
  };
  // Five in the plane and two out of it: leaving those two out leaves a flat group.
  const Geometry two_out = geometry_of(ring(5, 0.0, {{1.0, 0.0, 1.0}, {0.0, 1.0, 1.0}}));
  EXPECT_TRUE(check_parity_coverage(two_out).empty());
  const std::optional<CoverageFinding> thin = find_thin_epsa_group(two_out, NoiseModel::uniform(7, 0.01));
  ASSERT_TRUE(thin.has_value());
  EXPECT_EQ(thin->problem, CoverageProblem::thin_group_without_two);
  EXPECT_EQ(thin->sensor, 5);
  EXPECT_EQ(thin->other, 6);
  EXPECT_EQ(refusal(two_out), Setting::parity_groups);

  // Six sensors, the same: two out of a plane of four (no two of them on one axis).
  const Geometry six = geometry_of({{1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, -2, 0}, {1, 1, 1}, {-1, 1, 1}});
  EXPECT_TRUE(check_parity_coverage(six).empty());
  const std::optional<CoverageFinding> thin_six = find_thin_epsa_group(six, NoiseModel::uniform(6, 0.01));
  ASSERT_TRUE(thin_six.has_value());
  EXPECT_EQ(thin_six->problem, CoverageProblem::thin_group_without_two);
  EXPECT_EQ(refusal(six), Setting::parity_groups);

  // With five, EPSA needs no leave-two-out group: the same flaw is no refusal.
  const Geometry five = geometry_of(ring(3, 0.0, {{1.0, 1.0, 1.0}, {-1.0, 1.0, 1.0}}));
  EXPECT_FALSE(find_thin_epsa_group(five, NoiseModel::uniform(5, 0.01)).has_value());
  EXPECT_EQ(refusal(five), std::nullopt);
}

TEST(ParityCoverage, ANoiseModelOfAnotherSizeIsRefusedAsTheSigmas) {
  try {
    (void)find_thin_epsa_group(Geometry::cone(7), NoiseModel::uniform(6, 0.01));
    ADD_FAILURE() << "accepted";
  } catch (const ConfigurationError& e) {
    EXPECT_EQ(e.setting(), Setting::sensor_sigmas);
  }
}

}  // namespace
}  // namespace rimu::fdi
