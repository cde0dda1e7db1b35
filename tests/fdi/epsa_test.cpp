#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fdi/extended_parity_space.hpp"
#include "fdi/parity_matrix.hpp"

namespace rimu::fdi {
namespace {

constexpr double kNoiseSigma_mps2 = 0.01;  // m/s^2
const Eigen::Vector3d kSpecificForce(0.4, -0.3, 9.81);

std::vector<double> measure(const Geometry& g, const Eigen::Vector3d& x,
                            const std::vector<std::pair<int, double>>& faults = {}) {
  std::vector<double> m(static_cast<std::size_t>(g.sensor_count()));
  for (int k = 0; k < g.sensor_count(); ++k) m[static_cast<std::size_t>(k)] = g.axis(k).dot(x);
  for (auto [k, f] : faults) m[static_cast<std::size_t>(k)] += f;
  return m;
}

EpsaSettings with_method(Method method) {
  EpsaSettings s;
  s.method = method;
  return s;
}

class ConeEpsa : public ::testing::Test {
 protected:
  Geometry geometry = Geometry::cone();
  NoiseModel noise = NoiseModel::uniform(7, kNoiseSigma_mps2);
  ExtendedParitySpace epsa{geometry, noise, with_method(Method::epsa)};
  ExtendedParitySpace modified{geometry, noise, with_method(Method::modified_epsa)};
  EpochResult result;
};

TEST_F(ConeEpsa, HealthyNoiseFreeIsNoFaultAndRecoversSpecificForce) {
  const auto m = measure(geometry, kSpecificForce);
  epsa.evaluate({m, SensorSet::first(7)}, result);
  EXPECT_EQ(result.fault_class, FaultClass::none);
  EXPECT_EQ(result.fdn, 0);
  EXPECT_TRUE(result.isolated.empty());
  EXPECT_LT(result.fd_all, 1e-24);
  ASSERT_TRUE(result.specific_force_valid);
  EXPECT_LT((result.specific_force_mps2 - kSpecificForce).norm(), 1e-12);
  // Cone at the magic angle: (H^T H)^-1 = 3/7 I.
  EXPECT_TRUE(result.specific_force_covariance.isApprox(
      kNoiseSigma_mps2 * kNoiseSigma_mps2 * 3.0 / 7.0 * Eigen::Matrix3d::Identity(), 1e-3));
}

TEST_F(ConeEpsa, NoiseFreeSingleFaultOnEachSensor) {
  for (int k = 0; k < 7; ++k) {
    const double fault = (k % 2 ? -1.0 : 1.0) * 0.25;
    const auto m = measure(geometry, kSpecificForce, {{k, fault}});
    epsa.evaluate({m, SensorSet::first(7)}, result);
    EXPECT_EQ(result.fdn, 6) << "sensor " << k + 1;
    EXPECT_EQ(result.fault_class, FaultClass::fault1);
    EXPECT_EQ(result.isolated, SensorSet{k});
    EXPECT_NEAR(result.fault_estimate_mps2[static_cast<std::size_t>(k)], fault, 1e-12);
    EXPECT_LT((result.specific_force_mps2 - kSpecificForce).norm(), 1e-12);
    EXPECT_LT(result.fd_without[static_cast<std::size_t>(k)], 1e-15);
  }
}

TEST_F(ConeEpsa, NoiseFreeEqualSameSignDoubleFaultOnEveryPair) {
  for (int j = 1; j < 7; ++j) {
    for (int i = 0; i < j; ++i) {
      const auto m = measure(geometry, kSpecificForce, {{i, 0.3}, {j, 0.3}});
      epsa.evaluate({m, SensorSet::first(7)}, result);
      EXPECT_EQ(result.fdn, 7) << "pair " << i + 1 << "-" << j + 1;
      EXPECT_EQ(result.fault_class, FaultClass::fault2);
      EXPECT_EQ(result.isolated, (SensorSet{i, j}));
      EXPECT_NEAR(result.fault_estimate_mps2[static_cast<std::size_t>(i)], 0.3, 1e-12);
      EXPECT_NEAR(result.fault_estimate_mps2[static_cast<std::size_t>(j)], 0.3, 1e-12);
      EXPECT_LT((result.specific_force_mps2 - kSpecificForce).norm(), 1e-12);
    }
  }
}

// For the paper's cone every group that holds both faulty sensors sees more parity than the
// groups that hold one, whatever the two magnitudes: a noise-free fault 3 cannot happen there,
// which is why Table 2's fault-3 column is all zeros.
TEST_F(ConeEpsa, ConeAdmitsNoNoiseFreeFault3) {
  for (int j = 1; j < 7; ++j) {
    for (int step = 0; step < 360; ++step) {
      const double phi = step * std::numbers::pi / 360.0;
      const auto m = measure(geometry, Eigen::Vector3d::Zero(), {{0, std::cos(phi)}, {j, std::sin(phi)}});
      epsa.evaluate({m, SensorSet::first(7)}, result);
      double min_single = std::min(result.fd_without[0], result.fd_without[static_cast<std::size_t>(j)]);
      double max_both = 0.0;
      for (int k = 1; k < 7; ++k) {
        if (k != j) max_both = std::max(max_both, result.fd_without[static_cast<std::size_t>(k)]);
      }
      EXPECT_LT(min_single, max_both) << "pair 1-" << j + 1 << " phi " << phi;
    }
  }
}

// A geometry where a double fault can hide in the groups holding both sensors (found by a
// random search over 7-axis geometries): there EPSA sees FDN = 2 and isolates by section 4.3.
TEST(Fault3, ConstructedCancellingDoubleFaultIsIsolated) {
  const std::vector<std::array<double, 3>> axes = {
      {-1.1772, 0.3258, 1.4604},  {0.5318, 2.5298, 2.5415},  {-0.8727, 0.7728, -0.6658}, {1.1743, 0.0077, -0.0927},
      {1.1114, -0.4732, -0.0529}, {0.5082, 1.1083, -0.8429}, {1.7223, -0.0295, -0.6190}};
  const Geometry g = Geometry::from_axes(axes);
  const double phi = 58.0 * std::numbers::pi / 180.0;
  const std::array<double, 2> direction = {std::cos(phi), std::sin(phi)};

  // Parity energy of the unit-magnitude fault in each leave-one-out group, from V directly.
  std::array<double, 7> energy{};
  for (int out = 0; out < 7; ++out) {
    AxisMatrix h(6, 3);
    SensorVector f(6);
    for (int k = 0, r = 0; k < 7; ++k) {
      if (k == out) continue;
      h.row(r) = g.axes().row(k);
      f(r++) = k == 0 ? direction[0] : (k == 1 ? direction[1] : 0.0);
    }
    const ParityMatrix v(h);
    energy[static_cast<std::size_t>(out)] = ParityMatrix::fault_detection(v.parity(f));
  }
  const double single = std::min(energy[0], energy[1]);
  double both = 0.0;
  for (int k = 2; k < 7; ++k) both = std::max(both, energy[static_cast<std::size_t>(k)]);
  ASSERT_GT(single, both) << "this geometry no longer lets the pair cancel";

  // Scale the fault so the 6-group threshold sits between the two energies.
  const NoiseModel noise = NoiseModel::uniform(7, kNoiseSigma_mps2);
  ExtendedParitySpace engine(g, noise, with_method(Method::epsa));
  const double scale = std::sqrt(engine.threshold(6) / std::sqrt(single * both));
  const auto m = measure(g, kSpecificForce, {{0, scale * direction[0]}, {1, scale * direction[1]}});
  EpochResult r;
  engine.evaluate({m, SensorSet::first(7)}, r);
  EXPECT_EQ(r.fdn, 2);
  EXPECT_EQ(r.detecting_groups, (SensorSet{0, 1}));
  EXPECT_EQ(r.fault_class, FaultClass::fault3);
  EXPECT_EQ(r.isolated, (SensorSet{0, 1}));
  EXPECT_NEAR(r.fault_estimate_mps2[0], scale * direction[0], 1e-10);
  EXPECT_NEAR(r.fault_estimate_mps2[1], scale * direction[1], 1e-10);
}

// A double fault whose second sensor is too small for the 6-sensor group to see: EPSA calls it
// a single fault; the jump in both sensors' outputs (DSD, eq. 6) makes Modified-EPSA call it
// a double fault and isolate both.
TEST_F(ConeEpsa, ModifiedEpsaMovesMissedDoubleFaultFromFault1ToFault2) {
  const auto previous = measure(geometry, kSpecificForce);
  const auto m = measure(geometry, kSpecificForce, {{0, 30 * kNoiseSigma_mps2}, {3, 3.5 * kNoiseSigma_mps2}});
  const EpochInput input{m, SensorSet::first(7), previous, SensorSet::first(7)};

  epsa.evaluate(input, result);
  EXPECT_EQ(result.fdn, 6);
  EXPECT_EQ(result.fault_class, FaultClass::fault1);
  EXPECT_EQ(result.isolated, SensorSet{0});

  modified.evaluate(input, result);
  EXPECT_EQ(result.epsa_class, FaultClass::fault1);
  EXPECT_EQ(result.fdn2, 2);
  EXPECT_EQ(result.dsd_flagged, (SensorSet{0, 3}));
  EXPECT_EQ(result.fault_class, FaultClass::fault2);
  EXPECT_EQ(result.isolated, (SensorSet{0, 3}));
  EXPECT_NEAR(result.fault_estimate_mps2[3], 3.5 * kNoiseSigma_mps2, 1e-12);
}

// The vehicle's own motion between t-1 and t moves every sensor's output: the paper's raw DSD
// then flags them all and FDN2 says nothing. Differencing against the motion fitted to the
// best-agreeing sensors recovers the two that jumped.
TEST_F(ConeEpsa, MotionCompensatedDsdSeesThroughVehicleMotion) {
  const auto previous = measure(geometry, kSpecificForce);
  const Eigen::Vector3d moved = kSpecificForce + Eigen::Vector3d(0.3, -0.2, 0.1);
  const auto m = measure(geometry, moved, {{0, 30 * kNoiseSigma_mps2}, {3, 3.5 * kNoiseSigma_mps2}});
  const EpochInput input{m, SensorSet::first(7), previous, SensorSet::first(7)};

  modified.evaluate(input, result);
  EXPECT_EQ(result.fdn2, 7) << "raw DSD sees the motion on every sensor";
  EXPECT_EQ(result.fault_class, FaultClass::fault1);

  EpsaSettings settings = with_method(Method::modified_epsa);
  settings.dsd_signal = DsdSignal::motion_compensated;
  ExtendedParitySpace compensated(geometry, noise, settings);
  compensated.evaluate(input, result);
  EXPECT_EQ(result.dsd_flagged, (SensorSet{0, 3}));
  EXPECT_EQ(result.fault_class, FaultClass::fault2);
  EXPECT_EQ(result.isolated, (SensorSet{0, 3}));
}

TEST_F(ConeEpsa, ModifiedEpsaKeepsSingleFaultWhenOneSensorJumps) {
  const auto previous = measure(geometry, kSpecificForce);
  const auto m = measure(geometry, kSpecificForce, {{5, 30 * kNoiseSigma_mps2}});
  modified.evaluate({m, SensorSet::first(7), previous, SensorSet::first(7)}, result);
  EXPECT_EQ(result.fdn2, 1);
  EXPECT_EQ(result.fault_class, FaultClass::fault1);
  EXPECT_EQ(result.isolated, SensorSet{5});
}

TEST_F(ConeEpsa, ModifiedEpsaWithoutPreviousEpochIsEpsa) {
  const auto m = measure(geometry, kSpecificForce, {{0, 30 * kNoiseSigma_mps2}, {3, 3.5 * kNoiseSigma_mps2}});
  modified.evaluate({m, SensorSet::first(7)}, result);
  EXPECT_EQ(result.fdn2, 0);
  EXPECT_EQ(result.fault_class, FaultClass::fault1);
}

TEST_F(ConeEpsa, DsdIgnoresSensorsMissingInEitherEpoch) {
  auto previous = measure(geometry, kSpecificForce);
  const auto m = measure(geometry, kSpecificForce, {{0, 30 * kNoiseSigma_mps2}, {3, 3.5 * kNoiseSigma_mps2}});
  modified.evaluate({m, SensorSet::first(7), previous, SensorSet::first(7).without(3)}, result);
  EXPECT_EQ(result.dsd_flagged, SensorSet{0});
  EXPECT_EQ(result.fault_class, FaultClass::fault1);
}

TEST_F(ConeEpsa, PsaIsolatesSingleFaultByFi) {
  ExtendedParitySpace psa(geometry, noise, with_method(Method::psa));
  for (int k = 0; k < 7; ++k) {
    const auto m = measure(geometry, kSpecificForce, {{k, -20 * kNoiseSigma_mps2}});
    psa.evaluate({m, SensorSet::first(7)}, result);
    EXPECT_EQ(result.fault_class, FaultClass::fault1);
    EXPECT_EQ(result.isolated, SensorSet{k});
    EXPECT_NEAR(result.fault_estimate_mps2[static_cast<std::size_t>(k)], -20 * kNoiseSigma_mps2, 1e-12);
  }
  psa.evaluate({measure(geometry, kSpecificForce), SensorSet::first(7)}, result);
  EXPECT_EQ(result.fault_class, FaultClass::none);
}

// Unavailable sensors (missing, stale, already isolated) are left out; whatever their slots
// hold must not matter.
TEST_F(ConeEpsa, SixSensorsStillIsolateSingleAndDoubleFaults) {
  const SensorSet six = SensorSet::first(7).without(2);
  auto m = measure(geometry, kSpecificForce, {{4, 0.2}});
  m[2] = std::numeric_limits<double>::quiet_NaN();
  epsa.evaluate({m, six}, result);
  EXPECT_EQ(result.sensors_in_use, 6);
  EXPECT_TRUE(result.non_finite.empty());
  EXPECT_EQ(result.fdn, 5);
  EXPECT_EQ(result.fault_class, FaultClass::fault1);
  EXPECT_EQ(result.isolated, SensorSet{4});
  EXPECT_TRUE(std::isnan(result.fd_without[2]));

  m = measure(geometry, kSpecificForce, {{0, 0.2}, {5, 0.2}});
  m[2] = 1e9;
  epsa.evaluate({m, six}, result);
  EXPECT_EQ(result.fdn, 6);
  EXPECT_EQ(result.fault_class, FaultClass::fault2);
  EXPECT_EQ(result.isolated, (SensorSet{0, 5}));
  EXPECT_LT((result.specific_force_mps2 - kSpecificForce).norm(), 1e-10);
}

TEST_F(ConeEpsa, FiveSensorsIsolateSingleFaultsOnly) {
  const SensorSet five = SensorSet::first(7).without(1).without(4);
  auto m = measure(geometry, kSpecificForce, {{6, 0.2}});
  epsa.evaluate({m, five}, result);
  EXPECT_EQ(result.fault_class, FaultClass::fault1);
  EXPECT_EQ(result.isolated, SensorSet{6});

  m = measure(geometry, kSpecificForce, {{0, 0.2}, {6, 0.2}});
  epsa.evaluate({m, five}, result);
  EXPECT_EQ(result.fdn, 5);
  EXPECT_EQ(result.fault_class, FaultClass::not_isolable);
  EXPECT_TRUE(result.isolated.empty());
}

TEST_F(ConeEpsa, FourSensorsDetectOnlyAndThreeCannotTest) {
  const SensorSet four{0, 2, 4, 6};
  auto m = measure(geometry, kSpecificForce, {{2, 0.2}});
  epsa.evaluate({m, four}, result);
  EXPECT_EQ(result.fault_class, FaultClass::not_isolable);
  EXPECT_TRUE(result.isolated.empty());
  epsa.evaluate({measure(geometry, kSpecificForce), four}, result);
  EXPECT_EQ(result.fault_class, FaultClass::none);
  ASSERT_TRUE(result.specific_force_valid);

  epsa.evaluate({m, SensorSet{0, 2, 4}}, result);
  EXPECT_EQ(result.fault_class, FaultClass::insufficient_sensors);
  EXPECT_EQ(result.sensors_in_use, 3);
}

TEST_F(ConeEpsa, NonFiniteMeasurementIsDroppedNotBlamed) {
  auto m = measure(geometry, kSpecificForce);
  m[3] = std::numeric_limits<double>::infinity();
  epsa.evaluate({m, SensorSet::first(7)}, result);
  EXPECT_EQ(result.non_finite, SensorSet{3});
  EXPECT_EQ(result.sensors_in_use, 6);
  EXPECT_EQ(result.fault_class, FaultClass::none);
  EXPECT_TRUE(std::isfinite(result.fd_all));
}

TEST_F(ConeEpsa, SteadyStateReusesTablesAndGivesIdenticalResults) {
  const auto m = measure(geometry, kSpecificForce, {{1, 0.1}});
  const int before = epsa.table_builds();
  epsa.evaluate({m, SensorSet::first(7).without(5)}, result);
  const EpochResult first = result;
  for (int repeat = 0; repeat < 100; ++repeat) {
    epsa.evaluate({m, SensorSet::first(7)}, result);
    epsa.evaluate({m, SensorSet::first(7).without(5)}, result);
  }
  EXPECT_EQ(epsa.table_builds(), before + 1);
  // Bit for bit, deliberately: the cached table must give the very same doubles, not close ones.
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
  EXPECT_EQ(std::memcmp(result.fd_without.data(), first.fd_without.data(), sizeof first.fd_without), 0);
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
  EXPECT_EQ(std::memcmp(result.fd_without_pair.data(), first.fd_without_pair.data(), sizeof first.fd_without_pair), 0);
  EXPECT_EQ(result.isolated, first.isolated);
}

// Unequal sigmas: whitening makes a fault of k sigma on a noisy sensor look like k sigma on
// a quiet one, so isolation follows the signal-to-noise ratio, not the raw magnitude.
TEST(UnequalNoise, WhiteningIsolatesByNoiseRatio) {
  const Geometry g = Geometry::cone();
  std::vector<double> sigmas(7, 0.01);
  sigmas[2] = 0.1;
  ExtendedParitySpace engine(g, NoiseModel(sigmas), with_method(Method::epsa));
  EpochResult r;
  // 0.05 m/s^2 is half a sigma on the noisy sensor 3 (five sigmas on any other): no fault.
  auto m = measure(g, kSpecificForce, {{2, 0.05}});
  engine.evaluate({m, SensorSet::first(7)}, r);
  EXPECT_EQ(r.fault_class, FaultClass::none);
  m = measure(g, kSpecificForce, {{2, 2.0}});
  engine.evaluate({m, SensorSet::first(7)}, r);
  EXPECT_EQ(r.fault_class, FaultClass::fault1);
  EXPECT_EQ(r.isolated, SensorSet{2});
  EXPECT_NEAR(r.fault_estimate_mps2[2], 2.0, 1e-10);
}

}  // namespace
}  // namespace rimu::fdi
