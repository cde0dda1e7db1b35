#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fdi/configuration_error.hpp"
#include "fdi/extended_parity_space.hpp"
#include "fdi/geometry.hpp"
#include "fdi/noise_model.hpp"
#include "fdi/thresholds.hpp"

namespace rimu::fdi {
namespace {

using ::testing::HasSubstr;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigurationError& e) {
    return e.what();
  }
  return "<no ConfigurationError>";
}

TEST(Geometry, ConeMatchesProtocolFormula) {
  const Geometry g = Geometry::cone();
  ASSERT_EQ(g.sensor_count(), 7);
  const double a = 54.74 * std::numbers::pi / 180.0;
  for (int k = 0; k < 7; ++k) {
    const double t = 2.0 * std::numbers::pi * k / 7.0;
    EXPECT_NEAR(g.axis(k).x(), std::sin(a) * std::cos(t), 1e-15);
    EXPECT_NEAR(g.axis(k).y(), std::sin(a) * std::sin(t), 1e-15);
    EXPECT_NEAR(g.axis(k).z(), std::cos(a), 1e-15);
  }
}

TEST(Geometry, ConeAtMagicAngleIsIsotropic) {
  const Geometry g = Geometry::cone();
  const Eigen::Matrix3d gram = g.axes().transpose() * g.axes();
  // At 54.74 deg (acos(1/sqrt 3) to 4 digits) H^T H = n/3 I: equal observability on every axis.
  EXPECT_TRUE(gram.isApprox(7.0 / 3.0 * Eigen::Matrix3d::Identity(), 1e-3));
}

TEST(Geometry, AxesAreNormalised) {
  const std::vector<std::array<double, 3>> axes = {{2, 0, 0}, {0, 3, 0}, {0, 0, 0.5}, {1, 1, 1}, {-1, 2, 0}};
  const Geometry g = Geometry::from_axes(axes);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(g.axis(k).norm(), 1.0, 1e-15);
  EXPECT_NEAR(g.axis(3).x(), 1.0 / std::sqrt(3.0), 1e-15);
}

TEST(Geometry, RefusesSensorCountOutOfRange) {
  EXPECT_THAT(error_of([] { Geometry::cone(3); }), HasSubstr("3 sensors"));
  EXPECT_THAT(error_of([] { Geometry::cone(17); }), HasSubstr("17 sensors"));
  const std::vector<std::array<double, 3>> three = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_THAT(error_of([&] { Geometry::from_axes(three); }), HasSubstr("4 to 16"));
}

TEST(Geometry, RefusesNonFiniteEntryNamingTheSensor) {
  std::vector<std::array<double, 3>> axes = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {1, -1, 0}};
  axes[3][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of([&] { Geometry::from_axes(axes); }), HasSubstr("sensor 4"));
  axes[3][1] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(error_of([&] { Geometry::from_axes(axes); }), HasSubstr("non-finite"));
}

TEST(Geometry, RefusesZeroAxis) {
  const std::vector<std::array<double, 3>> axes = {{1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 1, 1}, {1, -1, 0}};
  EXPECT_THAT(error_of([&] { Geometry::from_axes(axes); }), HasSubstr("sensor 3 is the zero vector"));
}

TEST(Geometry, RefusesRankDeficientAxes) {
  // Every axis in the x-y plane: vertical specific force is unobservable.
  const std::vector<std::array<double, 3>> planar = {{1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, -1, 0}, {2, 1, 0}};
  EXPECT_THAT(error_of([&] { Geometry::from_axes(planar); }), HasSubstr("rank 2 of 3"));
  const std::vector<std::array<double, 3>> collinear = {{1, 0, 0}, {-1, 0, 0}, {2, 0, 0}, {1, 0, 0}};
  EXPECT_THAT(error_of([&] { Geometry::from_axes(collinear); }), HasSubstr("rank 1 of 3"));
}

TEST(Geometry, RefusesBadConeAngle) {
  EXPECT_THAT(error_of([] { Geometry::cone(7, 0.0); }), HasSubstr("half-angle"));
  EXPECT_THAT(error_of([] { Geometry::cone(7, std::numeric_limits<double>::quiet_NaN()); }), HasSubstr("half-angle"));
}

TEST(NoiseModel, RefusesBadSigmaNamingTheSensor) {
  const std::vector<double> sigmas = {0.01, 0.01, -0.02, 0.01};
  EXPECT_THAT(error_of([&] { NoiseModel{sigmas}; }), HasSubstr("sensor 3"));
  EXPECT_THAT(error_of([] { NoiseModel::uniform(7, 0.0); }), HasSubstr("finite and positive"));
  EXPECT_THAT(error_of([] { NoiseModel::uniform(7, std::numeric_limits<double>::infinity()); }),
              HasSubstr("finite and positive"));
}

TEST(NoiseModel, ReferenceSigmaIsRmsAndWhiteningIsItsRatio) {
  const std::vector<double> sigmas = {1.0, 2.0, 2.0, 1.0};
  const NoiseModel noise(sigmas);
  EXPECT_NEAR(noise.reference_sigma_mps2(), std::sqrt(2.5), 1e-15);
  EXPECT_NEAR(noise.whitening(1), std::sqrt(2.5) / 2.0, 1e-15);
}

TEST(Thresholds, AreChiSquareQuantiles) {
  // Independent values from a printed chi-square table.
  EXPECT_NEAR(chi_square_threshold(0.05, 3), 7.8147, 1e-4);
  EXPECT_NEAR(chi_square_threshold(0.05, 2), 5.9915, 1e-4);
  EXPECT_NEAR(chi_square_threshold(0.01, 1), 6.6349, 1e-4);
  EXPECT_NEAR(chi_square_threshold(0.10, 4), 7.7794, 1e-4);
  EXPECT_NEAR(fd_threshold(0.05, 3, 0.01), 7.8147e-4, 1e-8);
}

TEST(Thresholds, RefuseBadProbabilityAndDegreesOfFreedom) {
  EXPECT_THAT(error_of([] { chi_square_threshold(0.0, 3); }), HasSubstr("false-alarm probability"));
  EXPECT_THAT(error_of([] { chi_square_threshold(1.0, 3); }), HasSubstr("outside (0, 1)"));
  EXPECT_THAT(error_of([] { chi_square_threshold(std::numeric_limits<double>::quiet_NaN(), 3); }),
              HasSubstr("false-alarm probability"));
  EXPECT_THAT(error_of([] { chi_square_threshold(0.05, 0); }), HasSubstr("0 degrees of freedom"));
}

TEST(ExtendedParitySpaceConfig, RefusesMismatchedCountsAndBadSettings) {
  const Geometry g = Geometry::cone();
  EXPECT_THAT(error_of([&] { ExtendedParitySpace(g, NoiseModel::uniform(6, 0.01), {}); }),
              HasSubstr("7 sensors but the noise model 6"));
  EpsaSettings bad_pfa;
  bad_pfa.false_alarm_probability = 1.5;
  EXPECT_THAT(error_of([&] { ExtendedParitySpace(g, NoiseModel::uniform(7, 0.01), bad_pfa); }),
              HasSubstr("false-alarm probability"));
  EpsaSettings bad_t2;
  bad_t2.dsd_threshold_sigma = -1.0;
  EXPECT_THAT(error_of([&] { ExtendedParitySpace(g, NoiseModel::uniform(7, 0.01), bad_t2); }), HasSubstr("T2"));
}

TEST(ExtendedParitySpaceConfig, RefusesWrongMeasurementCountPerEpoch) {
  ExtendedParitySpace engine(Geometry::cone(), NoiseModel::uniform(7, 0.01), {});
  const std::array<double, 6> m{};
  EpochResult r;
  EXPECT_THROW(engine.evaluate({m, SensorSet::first(6)}, r), std::invalid_argument);
}

TEST(MethodNames, RoundTrip) {
  for (Method m : {Method::psa, Method::epsa, Method::modified_epsa}) {
    Method parsed{};
    ASSERT_TRUE(parse_method(to_string(m), parsed));
    EXPECT_EQ(parsed, m);
  }
  Method unused{};
  EXPECT_FALSE(parse_method("glr", unused));
}

}  // namespace
}  // namespace rimu::fdi
