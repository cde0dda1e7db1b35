// Bias tracking in the health engine (fdi/health/residual_bias_tracker.hpp): the walk of a
// healthy MEMS bias is followed, not isolated; faults are still isolated as fast; a walk past
// the bound becomes a fault (bias_drift); off means the paper's memoryless parity.

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include <gtest/gtest.h>

#include "fdi/configuration_error.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/health/residual_bias_tracker.hpp"
#include "tests/fdi/health_rig.hpp"

namespace rimu::fdi {
namespace {

// rimu-sim's healthy scenarios walk each bias by 2e-4 m/s^2/sqrt(s): after an hour that is
// 0.012 m/s^2 rms, more than the noise sigma.
constexpr double kWalkMps2PerSqrtS = 2e-4;
constexpr int kEpochsPerSecond = 100;

// The bias walk, one independent random walk per sensor.
class BiasWalk {
 public:
  explicit BiasWalk(std::uint64_t seed, int epochs_per_second = kEpochsPerSecond)
      : epochs_per_second_(epochs_per_second), rng_(seed) {}
  int epochs_per_second() const { return epochs_per_second_; }
  void step(Rig& rig) {
    const double per_epoch = kWalkMps2PerSqrtS * std::sqrt(1.0 / epochs_per_second_);
    for (double& b : rig.bias) b += per_epoch * normal_(rng_);
  }

 private:
  int epochs_per_second_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

struct RunTally {
  std::uint64_t isolations = 0;
  std::uint64_t suspect_epochs = 0;
};

RunTally walk_for(Rig& rig, BiasWalk& walk, int seconds) {
  for (int e = 0; e < seconds * walk.epochs_per_second(); ++e) {
    walk.step(rig);
    rig.step();
  }
  RunTally t;
  t.isolations = rig.engine().status().isolations_total;
  for (int k = 0; k < 7; ++k) t.suspect_epochs += rig.sensor(k).epochs_suspect;
  return t;
}

// The part of the true biases that parity sees: their least-squares residual on the cone.
Eigen::VectorXd visible_part(const Geometry& g, const std::array<double, 7>& bias) {
  Eigen::MatrixXd h(7, 3);
  Eigen::VectorXd b(7);
  for (int k = 0; k < 7; ++k) {
    h.row(k) = g.axis(k).transpose();
    b(k) = bias[static_cast<std::size_t>(k)];
  }
  return b - h * (h.transpose() * h).ldlt().solve(h.transpose() * b);
}

TEST(BiasTracking, AnHourOfHealthyBiasWalkIsFollowedNotIsolated) {
  Rig rig;
  BiasWalk walk(11);
  const RunTally t = walk_for(rig, walk, 3600);
  EXPECT_EQ(t.isolations, 0U);
  // 7 sensors x 360,000 epochs: suspicion is rare noise, not a drift building up.
  EXPECT_LT(t.suspect_epochs, 200U);
  const Eigen::VectorXd visible = visible_part(rig.geometry(), rig.bias);
  EXPECT_GT(visible.norm(), 0.01) << "the walk should have moved the biases by about sigma";
  for (int k = 0; k < 7; ++k) {
    // The estimate lags the walk by about its movement within one time constant (20 s: 0.0009)
    // and carries the noise of 2000 epochs' mean (0.0002).
    EXPECT_NEAR(rig.sensor(k).bias_estimate_mps2, visible(k), 0.003) << "sensor " << k + 1;
    EXPECT_EQ(rig.sensor(k).state, SensorState::ok);
  }
}

TEST(BiasTracking, AtOneKilohertzTooTheWalkIsFollowedNotIsolated) {
  Rig rig({}, 3, 1'000'000);
  BiasWalk walk(13, 1000);
  const RunTally t = walk_for(rig, walk, 1800);
  EXPECT_EQ(t.isolations, 0U);
  EXPECT_LT(t.suspect_epochs, 2000U);
}

TEST(BiasTracking, WithoutTrackingTheSameHourEndsInFalseIsolations) {
  HealthEngineSettings settings;
  settings.bias_time_constant_epochs = 0;
  Rig rig(settings);
  BiasWalk walk(11);
  const RunTally t = walk_for(rig, walk, 3600);
  EXPECT_GT(t.isolations, 0U) << "the hour this tracking exists for";
  for (int k = 0; k < 7; ++k) EXPECT_EQ(rig.sensor(k).bias_estimate_mps2, 0.0);
}

TEST(BiasTracking, AStepFaultIsStillIsolatedWithinThreeEpochsAndItsEstimateStaysPut) {
  Rig rig;
  BiasWalk walk(12);
  walk_for(rig, walk, 600);
  const double learnt = rig.sensor(2).bias_estimate_mps2;
  rig.bias[2] += 0.1;  // 10 sigma
  int epochs = 0;
  while (rig.sensor(2).state != SensorState::faulty && epochs < 50) {
    walk.step(rig);
    rig.step();
    ++epochs;
  }
  EXPECT_LE(epochs, 3);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{}.with(2));
  walk_for(rig, walk, 120);
  EXPECT_EQ(rig.sensor(2).bias_estimate_mps2, learnt) << "a latched sensor's fault is never learnt";
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{}.with(2)) << "the other six go on tracking";
  EXPECT_NEAR(rig.sensor(2).fault_estimate_mps2, 0.1, 0.02);
}

TEST(BiasTracking, ASmallStepIsIsolatedLongBeforeTheTrackerCouldAbsorbIt) {
  Rig rig;
  rig.run(60 * kEpochsPerSecond);
  rig.bias[4] += 0.03;  // 3 sigma: needs the sequential detector's long windows
  int epochs = 0;
  while (rig.sensor(4).state != SensorState::faulty && epochs < 1000) {
    rig.step();
    ++epochs;
  }
  EXPECT_EQ(rig.sensor(4).state, SensorState::faulty);
  EXPECT_LE(epochs, 64);
}

TEST(BiasTracking, ADriftPastTheBoundBecomesAFaultOfItsOwn) {
  HealthEngineSettings settings;
  settings.bias_limit_mps2 = 0.02;
  Rig rig(settings);
  ASSERT_NE(settings.bias_limit_mps2, HealthEngineSettings::kDefaultBiasLimitMps2);
  // 5e-5 m/s^2 per second: the tracker follows it (lag 0.001) until the bound. What it tracks
  // is the visible part, 4/7 of a lone sensor's bias on this cone (1 - its leverage 3/7), so
  // the bound is met when the bias is 0.035, at 700 s.
  const double per_epoch = 5e-5 / kEpochsPerSecond;
  int epoch = 0;
  while (rig.sensor(1).state != SensorState::faulty && epoch < 1200 * kEpochsPerSecond) {
    rig.bias[1] += per_epoch;
    rig.step();
    ++epoch;
  }
  const double seconds = static_cast<double>(epoch) / kEpochsPerSecond;
  EXPECT_EQ(rig.sensor(1).state, SensorState::faulty);
  EXPECT_EQ(rig.sensor(1).reason, HealthReason::bias_drift);
  EXPECT_GT(seconds, 680.0) << "within the bound the drift is a bias, not a fault";
  EXPECT_LT(seconds, 780.0);
  EXPECT_NEAR(rig.sensor(1).fault_estimate_mps2, rig.bias[1], 0.003) << "the lone bias it implies";
  // Its own kind of decision (not EPSA's fault1), and a confident one: a lone bias on sensor 2
  // explains the tracked biases far better than one on any other sensor.
  EXPECT_EQ(rig.engine().status().last_isolation, IsolationClass::bias_drift);
  EXPECT_GT(rig.sensor(1).confidence, 0.99);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{}.with(1));
  // Its pattern left the others' estimates: what they carried of it was its, not theirs.
  for (int k : {0, 2, 3, 4, 5, 6}) EXPECT_LT(std::abs(rig.sensor(k).bias_estimate_mps2), 0.002) << "sensor " << k + 1;
  rig.run(60 * kEpochsPerSecond);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{}.with(1)) << "the other six stay ok";
}

TEST(BiasTracking, BadSettingsAreRefused) {
  HealthEngineSettings settings;
  settings.bias_time_constant_epochs = -1;
  EXPECT_THROW(HealthEngine(Geometry::cone(), NoiseModel::uniform(7, kSigma), settings), ConfigurationError);
  settings.bias_time_constant_epochs = 2000;
  settings.bias_limit_mps2 = std::nan("");
  EXPECT_THROW(HealthEngine(Geometry::cone(), NoiseModel::uniform(7, kSigma), settings), ConfigurationError);
}

TEST(ResidualBiasTracker, EachEpochMovesOneTimeConstantsShareAndALoneBiasCanBeTakenOut) {
  ResidualBiasTracker tracker(3, 10);
  const std::array<double, 3> residual{1.0, -1.0, 1.0};
  tracker.learn(SensorSet{}.with(0).with(1), residual);
  EXPECT_DOUBLE_EQ(tracker.estimate_mps2(0), 0.1);
  EXPECT_DOUBLE_EQ(tracker.estimate_mps2(1), -0.1);
  EXPECT_EQ(tracker.estimate_mps2(2), 0.0) << "only the sensors named learn";
  const std::array<double, 3> not_finite{std::nan(""), 0.0, 0.0};
  tracker.learn(SensorSet{}.with(0), not_finite);
  EXPECT_DOUBLE_EQ(tracker.estimate_mps2(0), 0.1);
  const std::array<double, 3> column{0.5, -0.25, -0.25};
  tracker.remove(column, SensorSet::first(3), 0.2);
  EXPECT_DOUBLE_EQ(tracker.estimate_mps2(0), 0.0);
  EXPECT_DOUBLE_EQ(tracker.estimate_mps2(1), -0.05);
  EXPECT_DOUBLE_EQ(tracker.estimate_mps2(2), 0.05);
  ResidualBiasTracker off(3, 0);
  off.learn(SensorSet::first(3), residual);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.estimate_mps2(0), 0.0);
}

}  // namespace
}  // namespace rimu::fdi
