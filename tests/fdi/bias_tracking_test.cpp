// Bias tracking in the health engine (fdi/health/residual_bias_tracker.hpp): the walk of a
// healthy MEMS bias is followed, not isolated; faults are still isolated as fast; a walk past
// the bound becomes a fault (bias_drift); off means the paper's memoryless parity.

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <span>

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
  // 5e-5 m/s^2 per second: the tracker follows it (lag 0.001). What it tracks is the visible
  // part only, and the biases are that plus any specific-force-like offset: a lone bias on this
  // cone is beyond the budget in every explanation at 2.5 times it, and only sensor 2 can be the
  // one beyond from 3.13 times it (0.0626), at 1252 s; before, a neighbour could be it instead.
  const double per_epoch = 5e-5 / kEpochsPerSecond;
  int epoch = 0;
  while (rig.sensor(1).state != SensorState::faulty && epoch < 1800 * kEpochsPerSecond) {
    rig.bias[1] += per_epoch;
    rig.step();
    ++epoch;
  }
  const double seconds = static_cast<double>(epoch) / kEpochsPerSecond;
  EXPECT_EQ(rig.sensor(1).state, SensorState::faulty);
  EXPECT_EQ(rig.sensor(1).reason, HealthReason::bias_drift);
  EXPECT_GT(seconds, 1230.0) << "while a neighbour could be the one beyond the budget, nothing is latched";
  EXPECT_LT(seconds, 1330.0);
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

// The residual projector's row of sensor 1 on the cone (its largest visible part per bias).
Eigen::VectorXd projector_row(const Geometry& g, int sensor) {
  std::array<double, 7> unit{};
  Eigen::VectorXd row(7);
  for (int j = 0; j < 7; ++j) {
    unit.fill(0.0);
    unit[static_cast<std::size_t>(j)] = 1.0;
    row(j) = visible_part(g, unit)(sensor);
  }
  return row;
}

// Within the budget, each bias at 0.028 (the default budget 0.03) with the sign that adds to
// sensor 1's visible part: that part is 0.045, past the budget, yet every sensor is within it.
std::array<double, 7> within_budget_pushing_sensor_1(const Geometry& g) {
  const Eigen::VectorXd row = projector_row(g, 0);
  std::array<double, 7> bias{};
  for (int j = 0; j < 7; ++j) bias[static_cast<std::size_t>(j)] = row(j) >= 0.0 ? 0.028 : -0.028;
  return bias;
}

// Moves the biases to `target` at `rate` m/s^2 per second each (slow enough for the tracker),
// stopping at the first latch; the epochs run.
int ramp_to(Rig& rig, const std::array<double, 7>& target, double rate) {
  const double per_epoch = rate / kEpochsPerSecond;
  int epochs = 0;
  bool moving = true;
  while (moving && faulty_set(rig.engine().status()).empty()) {
    moving = false;
    for (int k = 0; k < 7; ++k) {
      double& b = rig.bias[static_cast<std::size_t>(k)];
      const double gap = target[static_cast<std::size_t>(k)] - b;
      b += std::clamp(gap, -per_epoch, per_epoch);
      moving = moving || gap != 0.0;
    }
    rig.step();
    ++epochs;
  }
  return epochs;
}

TEST(BiasTracking, BiasesAllWithinTheBudgetAreNeverAFaultThoughAVisiblePartPassesIt) {
  Rig rig;
  const std::array<double, 7> target = within_budget_pushing_sensor_1(rig.geometry());
  ramp_to(rig, target, 2e-5);
  rig.run(120 * kEpochsPerSecond);
  ASSERT_GT(std::abs(rig.sensor(0).bias_estimate_mps2), 0.04) << "the case: a visible part past the budget";
  for (int k = 0; k < 7; ++k) ASSERT_LE(std::abs(rig.bias[static_cast<std::size_t>(k)]), 0.03);
  EXPECT_EQ(rig.engine().status().isolations_total, 0U);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{});
}

TEST(BiasTracking, ASensorWalkingPastTheBudgetIsLatchedNotItsNeighbourWithin) {
  Rig rig;
  std::array<double, 7> target = within_budget_pushing_sensor_1(rig.geometry());
  ramp_to(rig, target, 2e-5);
  ASSERT_EQ(faulty_set(rig.engine().status()), SensorSet{});
  // Sensor 2 walks on, away from its neighbour 1 (whose visible part it pushes further), until
  // it alone can be the one beyond (0.14 here): 1 was the best lone explanation until 0.145.
  target[1] = -0.2;
  ramp_to(rig, target, 2e-5);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{}.with(1)) << "sensor 2, not a neighbour within";
  EXPECT_EQ(rig.sensor(1).reason, HealthReason::bias_drift);
  EXPECT_GT(std::abs(rig.bias[1]), 0.13);
  EXPECT_LT(std::abs(rig.bias[1]), 0.16);
  for (int k : {0, 2, 3, 4, 5, 6}) EXPECT_LE(std::abs(rig.bias[static_cast<std::size_t>(k)]), 0.03);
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

TEST(ResidualBiasTracker, ASensorIsBeyondTheBudgetOnlyWhereNoExplanationKeepsItWithin) {
  const Geometry g = Geometry::cone();
  std::array<Eigen::Vector3d, kMaxSensors> axes{};
  for (int k = 0; k < 7; ++k) axes[static_cast<std::size_t>(k)] = g.axis(k);
  const SensorSet all = SensorSet::first(7);
  // A time constant of one epoch: the estimates are the residual learnt, the visible part.
  auto tracking = [&](const std::array<double, 7>& bias) {
    ResidualBiasTracker tracker(7, 1);
    const Eigen::VectorXd visible = visible_part(g, bias);
    tracker.learn(all, std::span<const double>(visible.data(), 7));
    return tracker;
  };
  std::array<double, 7> lone{};
  lone[1] = 0.07;  // visible 0.04: past 0.03, yet all seven within it for some offset
  EXPECT_EQ(tracking(lone).beyond_budget(all, axes, 0.03), ResidualBiasTracker::kWithinBudget);
  lone[1] = 0.08;  // beyond in every explanation, but its neighbours 1 and 3 might be the one
  EXPECT_EQ(tracking(lone).beyond_budget(all, axes, 0.03), ResidualBiasTracker::kAmbiguous);
  lone[1] = 0.1;
  EXPECT_EQ(tracking(lone).beyond_budget(all, axes, 0.03), 1);
  EXPECT_EQ(tracking(lone).beyond_budget(all.without(1), axes, 0.03), ResidualBiasTracker::kWithinBudget)
      << "without it, what the others show of it is explained within";
  std::array<double, 7> two{};
  two[0] = 0.3;
  two[3] = -0.3;
  EXPECT_EQ(tracking(two).beyond_budget(all, axes, 0.03), ResidualBiasTracker::kSeveral);
  EXPECT_EQ(tracking(within_budget_pushing_sensor_1(g)).beyond_budget(all, axes, 0.03),
            ResidualBiasTracker::kWithinBudget);
}

}  // namespace
}  // namespace rimu::fdi
