// SequentialDetector, the health engine's default detector, black-box: its public API fed
// the whitened parity residuals the per-epoch core computes (as HealthEngine feeds it), on
// the paper's 7-sensor cone with noise from fixed seeds.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "fdi/configuration_error.hpp"
#include "fdi/extended_parity_space.hpp"
#include "fdi/health/sequential_detector.hpp"

namespace rimu::fdi {
namespace {

constexpr double kSigma = 0.01;  // m/s^2
constexpr int kCone = 7;

// Measurements of a moving vehicle, faults added per sensor, turned into the detector's input.
class SequentialRig {
 public:
  explicit SequentialRig(SequentialSettings settings = {}, std::uint64_t seed = 1, int sensors = kCone)
      : geometry_(Geometry::cone(sensors)),
        noise_(NoiseModel::uniform(sensors, kSigma)),
        core_(geometry_, noise_, EpsaSettings{Method::epsa}),
        detector_(geometry_, noise_, settings),
        rng_(seed),
        values_(static_cast<std::size_t>(sensors)),
        available_(SensorSet::first(sensors)) {}

  const SequentialDecision& step(double noise_scale = 1.0) {
    ++epoch_;
    const double t_s = 0.01 * static_cast<double>(epoch_);
    const Eigen::Vector3d specific_force(motion * 0.5 * std::sin(1.3 * t_s), motion * 0.2 * std::cos(0.7 * t_s), 9.81);
    for (int k = 0; k < geometry_.sensor_count(); ++k) {
      const auto i = static_cast<std::size_t>(k);
      values_[i] = geometry_.axis(k).dot(specific_force) + kSigma * normal_(rng_) + fault_mps2[i] +
                   (epoch_ % 2 == 0 ? 1.0 : -1.0) * alternating_mps2[i];
      if (extra_sigma_mps2[i] > 0.0) values_[i] += extra_sigma_mps2[i] * normal_(rng_);
    }
    core_.evaluate(EpochInput{values_, available_}, result_);
    if (!with_measurements) return detector_.update(available_, core_.whitened_residuals(), noise_scale);
    return detector_.update(available_, core_.whitened_residuals(), noise_scale, {}, values_);
  }

  // Epochs until `isolate` is non-empty (its decision left in `last`), or -1 within `limit`.
  int epochs_to_isolation(int limit) {
    for (int e = 1; e <= limit; ++e) {
      last = step();
      if (!last.isolate.empty()) return e;
    }
    return -1;
  }

  void set_available(SensorSet s) { available_ = s; }
  SequentialDetector& detector() { return detector_; }

  std::array<double, kMaxSensors> fault_mps2{};
  std::array<double, kMaxSensors> extra_sigma_mps2{};  // a noise increase
  std::array<double, kMaxSensors> alternating_mps2{};  // an error whose sign flips every epoch
  SequentialDecision last;
  double motion = 1.0;             // scales the vehicle's manoeuvre (0: at rest)
  bool with_measurements = false;  // hand the detector the values too (the onset step's range space)

 private:
  Geometry geometry_;
  NoiseModel noise_;
  ExtendedParitySpace core_;
  SequentialDetector detector_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::vector<double> values_;
  SensorSet available_;
  EpochResult result_;
  std::int64_t epoch_ = 0;
};

TEST(SequentialDetector, HealthyDataIsNeverIsolatedAtTheDefaultFalseDetectionLevel) {
  // 1e-8 per epoch: over 3 x 20000 epochs an isolation, or even a detection, would be a bug.
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    SequentialRig rig({}, seed);
    int detected = 0;
    for (int e = 0; e < 20000; ++e) {
      const SequentialDecision& d = rig.step();
      ASSERT_TRUE(d.isolate.empty()) << "seed " << seed << " epoch " << e;
      detected += d.detected;
      for (int k = 0; k < kCone; ++k) {
        ASSERT_TRUE(std::isfinite(d.evidence[static_cast<std::size_t>(k)]));
        ASSERT_GE(d.evidence[static_cast<std::size_t>(k)], 0.0);
      }
    }
    EXPECT_EQ(detected, 0) << "seed " << seed;
  }
}

TEST(SequentialDetector, ALooserFalseDetectionLevelDetectsHealthyDataAtMostThatOften) {
  // The windows share the probability (Bonferroni), so the rate stays below it, but not at 0:
  // a detector that never detects anything would pass the test above.
  SequentialSettings settings;
  settings.false_detection_per_epoch = 0.05;
  SequentialRig rig(settings, 7);
  constexpr int kEpochs = 20000;
  int detected = 0;
  for (int e = 0; e < kEpochs; ++e) detected += rig.step().detected;
  EXPECT_GT(detected, 0);
  EXPECT_LT(detected, static_cast<int>(0.05 * kEpochs));
}

TEST(SequentialDetector, ALargeStepIsIsolatedToItsSensorOnItsThirdEpoch) {
  // The first two epochs detect and name the suspect; the third makes it a persistent fault.
  for (int faulty = 0; faulty < kCone; ++faulty) {
    SequentialRig rig({}, 10 + static_cast<std::uint64_t>(faulty));
    for (int e = 0; e < 100; ++e) ASSERT_TRUE(rig.step().isolate.empty());
    rig.fault_mps2[static_cast<std::size_t>(faulty)] = 50.0 * kSigma;
    for (int e = 0; e < 2; ++e) {
      const SequentialDecision& d = rig.step();
      EXPECT_TRUE(d.detected);
      EXPECT_TRUE(d.isolate.empty());
      EXPECT_EQ(d.suspects, SensorSet{faulty});
    }
    ASSERT_EQ(rig.epochs_to_isolation(1), 1) << "sensor " << faulty + 1;
    EXPECT_EQ(rig.last.isolate, SensorSet{faulty});
    EXPECT_EQ(rig.last.kind, FaultClass::fault1);
    EXPECT_EQ(rig.last.window_epochs, 3);
    EXPECT_NEAR(rig.last.fault_estimate_mps2[static_cast<std::size_t>(faulty)], 50.0 * kSigma, 5.0 * kSigma);
    EXPECT_GT(rig.last.confidence, 0.99);
  }
}

TEST(SequentialDetector, ASmallStepIsIsolatedToItsSensorOnceTheWindowsHaveGathered) {
  // 2 sigma: invisible in one epoch, isolated as the longer windows average the noise away.
  for (std::uint64_t seed : {21U, 22U, 23U, 24U}) {
    SequentialRig rig({}, seed);
    for (int e = 0; e < 100; ++e) ASSERT_TRUE(rig.step().isolate.empty());
    rig.fault_mps2[3] = 2.0 * kSigma;
    const int epochs = rig.epochs_to_isolation(200);
    // About 25 epochs on these seeds: the window where 2 sigma reaches the thresholds.
    ASSERT_GT(epochs, 0) << "seed " << seed;
    EXPECT_GE(epochs, 8) << "seed " << seed;
    EXPECT_LE(epochs, 48) << "seed " << seed;
    EXPECT_EQ(rig.last.isolate, SensorSet{3}) << "seed " << seed;
    EXPECT_EQ(rig.last.kind, FaultClass::fault1);
    EXPECT_GT(rig.last.window_epochs, 1);
    EXPECT_NEAR(rig.last.fault_estimate_mps2[3], 2.0 * kSigma, 1.0 * kSigma);
  }
}

TEST(SequentialDetector, ADoubleFaultIsIsolatedAsThePair) {
  // Neighbours on the cone (the hardest pair to tell from others) and non-neighbours, with
  // the same and with opposite signs.
  const std::array<std::array<int, 2>, 3> pairs{{{0, 1}, {0, 3}, {2, 5}}};
  for (const auto& p : pairs) {
    for (const double sign : {1.0, -1.0}) {
      SequentialRig rig({}, 31);
      for (int e = 0; e < 100; ++e) ASSERT_TRUE(rig.step().isolate.empty());
      rig.fault_mps2[static_cast<std::size_t>(p[0])] = 20.0 * kSigma;
      rig.fault_mps2[static_cast<std::size_t>(p[1])] = sign * 20.0 * kSigma;
      const int epochs = rig.epochs_to_isolation(64);
      ASSERT_GT(epochs, 0) << p[0] + 1 << "," << p[1] + 1 << " sign " << sign;
      EXPECT_EQ(rig.last.isolate, (SensorSet{p[0], p[1]})) << p[0] + 1 << "," << p[1] + 1 << " sign " << sign;
      EXPECT_EQ(rig.last.kind, FaultClass::fault2);
      EXPECT_NEAR(rig.last.fault_estimate_mps2[static_cast<std::size_t>(p[0])], 20.0 * kSigma, 5.0 * kSigma);
      EXPECT_NEAR(rig.last.fault_estimate_mps2[static_cast<std::size_t>(p[1])], sign * 20.0 * kSigma, 5.0 * kSigma);
    }
  }
}

// Issue 15: on the cone, parity alone tells the neighbours 1-2 from their twin 3-7 only slowly
// (6.7 % of the pair's parity is left unexplained by the twin); at rest the epochs before the
// onset predict the specific force, and the jump of its estimate at the onset tells them apart.
int pair_isolations_within(int epochs, bool with_measurements, double motion, int& wrong) {
  int right = 0;
  for (std::uint64_t seed = 100; seed < 120; ++seed) {
    SequentialRig rig({}, seed);
    rig.motion = motion;
    rig.with_measurements = with_measurements;
    for (int e = 0; e < 100; ++e) rig.step();
    rig.fault_mps2[0] = 3.0 * kSigma;
    rig.fault_mps2[1] = 3.0 * kSigma;
    if (rig.epochs_to_isolation(epochs) < 0) continue;
    if (rig.last.isolate == SensorSet{0, 1}) {
      ++right;
    } else {
      ++wrong;
    }
  }
  return right;
}

TEST(SequentialDetector, AtRestTheOnsetStepTellsAPairFromItsParityTwin) {
  int wrong_with = 0, wrong_without = 0;
  const int with = pair_isolations_within(20, true, 0.0, wrong_with);
  const int without = pair_isolations_within(20, false, 0.0, wrong_without);
  EXPECT_GE(with, 19);
  EXPECT_EQ(wrong_with, 0);
  EXPECT_LE(without, 12) << "parity alone was expected to need longer on these seeds";
}

TEST(SequentialDetector, UnderAManoeuvreTheLocalTrendStillTellsAPairFromItsParityTwin) {
  // Strong motion (2 m/s^2 swings, 2.6 sigma per epoch): the epochs before the onset disagree
  // with a constant, and the local trend through the onset measures the step instead.
  int wrong_with = 0, wrong_without = 0;
  const int with = pair_isolations_within(20, true, 4.0, wrong_with);
  const int without = pair_isolations_within(20, false, 4.0, wrong_without);
  EXPECT_GE(with, 17) << "wrong " << wrong_with;
  // Not none: under motion about 1 % of such faults end on a wrong set (docs/fdi.md section 4).
  EXPECT_LE(wrong_with, 1);
  EXPECT_LE(without, 12) << "parity alone was expected to need longer on these seeds";
}

TEST(SequentialDetector, HealthyDataUnderAManoeuvreWithTheRangeEvidenceIsNeverIsolated) {
  SequentialRig rig({}, 8);
  rig.motion = 4.0;
  rig.with_measurements = true;
  for (int e = 0; e < 50000; ++e) ASSERT_TRUE(rig.step().isolate.empty()) << "epoch " << e;
}

TEST(SequentialDetector, ARampIsStillIsolatedToItsSensorWithTheRangeEvidence) {
  // No step at an onset: the fault grows 0.1 sigma per epoch from zero.
  for (std::uint64_t seed : {41U, 42U, 43U}) {
    SequentialRig rig({}, seed);
    rig.motion = 0.0;
    rig.with_measurements = true;
    for (int e = 0; e < 100; ++e) ASSERT_TRUE(rig.step().isolate.empty());
    int epochs = -1;
    for (int e = 1; e <= 200 && epochs < 0; ++e) {
      rig.fault_mps2[4] = 0.1 * kSigma * e;
      if (!rig.step().isolate.empty()) epochs = e;
    }
    ASSERT_GT(epochs, 0) << "seed " << seed;
    EXPECT_EQ(rig.detector().last_decision().isolate, SensorSet{4}) << "seed " << seed;
  }
}

TEST(SequentialDetector, HealthyDataAtRestWithTheRangeEvidenceIsNeverIsolated) {
  SequentialRig rig({}, 7);
  rig.motion = 0.0;
  rig.with_measurements = true;
  for (int e = 0; e < 50000; ++e) ASSERT_TRUE(rig.step().isolate.empty()) << "epoch " << e;
}

// The noise-increase path: one sensor's per-epoch magnitudes spreading far more than the others'.
TEST(SequentialDetector, ATenfoldNoiseIncreaseIsIsolatedToItsSensor) {
  SequentialRig rig;
  rig.extra_sigma_mps2[2] = 10.0 * kSigma;
  ASSERT_GT(rig.epochs_to_isolation(500), 0);
  EXPECT_EQ(rig.last.isolate, SensorSet{2});
}

// As much excess on one sensor, but not white: its sign alternates every epoch, as a vibration
// at the nodes' Nyquist rate the alignment under-reports did on the real flights. Without the
// whiteness test the noise path latched it.
TEST(SequentialDetector, AnErrorAlternatingInSignOnOneSensorIsNotANoiseIncrease) {
  SequentialRig rig;
  rig.alternating_mps2[2] = 10.0 * kSigma;
  EXPECT_EQ(rig.epochs_to_isolation(2000), -1) << "isolated " << rig.last.isolate.bits();
}

TEST(SequentialDetector, TheDecisionMarginHoldsIsolationBackWhileACompetitorStillFits) {
  // A margin no explanation can beat: a small step is isolated only once every competing
  // explanation is rejected outright: never earlier than with the default margin, on some
  // seeds later, and still to the right sensor.
  SequentialSettings cautious;
  cautious.decision_margin = 1e9;
  int held_back = 0;
  for (std::uint64_t seed = 41; seed < 49; ++seed) {
    SequentialRig free({}, seed);
    SequentialRig held(cautious, seed);  // the same noise, epoch by epoch
    free.fault_mps2[4] = held.fault_mps2[4] = 2.0 * kSigma;
    const int free_epochs = free.epochs_to_isolation(400);
    ASSERT_GT(free_epochs, 0) << "seed " << seed;
    int held_epochs = -1;
    for (int e = 1; e <= 400 && held_epochs < 0; ++e) {
      const SequentialDecision& d = held.step();
      if (!d.isolate.empty()) {
        held_epochs = e;
        EXPECT_EQ(d.isolate, SensorSet{4}) << "seed " << seed;
      }
    }
    ASSERT_GE(held_epochs, free_epochs) << "seed " << seed;
    held_back += held_epochs > free_epochs;
  }
  EXPECT_GT(held_back, 0);
}

TEST(SequentialDetector, RestartForgetsTheGatheredEvidence) {
  // The small step of above, isolated within 64 epochs when left alone; restarted every 4
  // epochs, the windows never grow long enough to see it.
  SequentialRig left_alone({}, 41);
  SequentialRig restarted({}, 41);
  left_alone.fault_mps2[3] = restarted.fault_mps2[3] = 2.0 * kSigma;
  ASSERT_GT(left_alone.epochs_to_isolation(200), 0);
  for (int e = 0; e < 400; ++e) {
    if (e % 4 == 0) restarted.detector().restart();
    const SequentialDecision& d = restarted.step();
    ASSERT_TRUE(d.isolate.empty()) << "epoch " << e;
    ASSERT_LE(d.window_epochs, 4);
  }
}

TEST(SequentialDetector, ADifferentSensorSetRestartsTheWindows) {
  // Evidence gathered with sensor 7 in use is not carried into epochs without it: the same
  // 2 sigma step takes as long to isolate from the change as from a fresh start.
  SequentialRig rig({}, 51);
  rig.fault_mps2[3] = 2.0 * kSigma;
  for (int e = 0; e < 3; ++e) ASSERT_TRUE(rig.step().isolate.empty());
  rig.set_available(SensorSet::first(6));
  const SequentialDecision& d = rig.step();
  EXPECT_TRUE(d.isolate.empty());
  EXPECT_FALSE(d.detected) << "one epoch of a 2 sigma step after the restart";
  EXPECT_EQ(d.evidence[6], 0.0);  // not in use: no evidence
}

TEST(SequentialDetector, FourSensorsDetectButCannotIsolate) {
  SequentialRig rig({}, 61, 4);
  for (int e = 0; e < 50; ++e) ASSERT_FALSE(rig.step().detected);
  rig.fault_mps2[1] = 50.0 * kSigma;
  const SequentialDecision& d = rig.step();
  EXPECT_TRUE(d.detected);
  EXPECT_TRUE(d.isolate.empty());
  EXPECT_TRUE(d.not_isolable);
}

TEST(SequentialDetector, FiveSensorsDoNotMistakeADoubleFaultForASingle) {
  // With five sensors a pair has no parity left to confirm it: detected, not isolable, and
  // above all no innocent sensor latched.
  SequentialRig rig({}, 71, 5);
  for (int e = 0; e < 50; ++e) ASSERT_FALSE(rig.step().detected);
  rig.fault_mps2[0] = 40.0 * kSigma;
  rig.fault_mps2[2] = -40.0 * kSigma;
  int not_isolable = 0;
  for (int e = 0; e < 64; ++e) {
    const SequentialDecision& d = rig.step();
    EXPECT_TRUE(d.detected);
    EXPECT_TRUE(d.isolate.empty()) << "epoch " << e << " latched " << d.isolate.lowest() + 1;
    not_isolable += d.not_isolable;
  }
  EXPECT_GT(not_isolable, 0);
}

TEST(SequentialDetector, FewerThanFourSensorsGiveNoDecision) {
  SequentialRig rig({}, 81);
  rig.fault_mps2[0] = 100.0 * kSigma;
  rig.set_available(SensorSet{0, 1, 2});
  for (int e = 0; e < 10; ++e) {
    const SequentialDecision& d = rig.step();
    EXPECT_FALSE(d.detected);
    EXPECT_TRUE(d.isolate.empty());
    EXPECT_FALSE(d.not_isolable);
  }
}

TEST(SequentialDetector, ALargerNoiseScaleHidesAFaultTheConfiguredSigmaShows) {
  // noise_scale multiplies sigma^2: at 4 (twice sigma) a 5 sigma step is no longer sure in one
  // epoch, at 1 it is.
  SequentialRig nominal({}, 91);
  SequentialRig scaled({}, 91);
  nominal.fault_mps2[5] = scaled.fault_mps2[5] = 8.0 * kSigma;
  EXPECT_TRUE(nominal.step(1.0).detected);
  EXPECT_FALSE(scaled.step(4.0).detected);
}

TEST(SequentialDetector, RefusesSettingsOutsideTheirRangeNamingTheSetting) {
  const Geometry cone = Geometry::cone();
  const NoiseModel noise = NoiseModel::uniform(kCone, kSigma);
  const auto refused = [&](SequentialSettings s) -> Setting {
    try {
      (void)SequentialDetector(cone, noise, s);
    } catch (const ConfigurationError& e) {
      return e.setting();
    }
    ADD_FAILURE() << "accepted";
    return Setting::sensor_axes;
  };
  for (const double p : {0.0, 1.0, -0.1, std::nan("")}) {
    SequentialSettings s;
    s.false_detection_per_epoch = p;
    EXPECT_EQ(refused(s), Setting::sequential_false_detection_per_epoch) << p;
    s = {};
    s.consistency_probability = p;
    EXPECT_EQ(refused(s), Setting::sequential_consistency_probability) << p;
  }
  for (const double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    SequentialSettings s;
    s.decision_margin = bad;
    EXPECT_EQ(refused(s), Setting::sequential_decision_margin) << bad;
    s = {};
    s.pair_penalty = bad;
    EXPECT_EQ(refused(s), Setting::sequential_pair_penalty) << bad;
  }
  SequentialSettings zero_margins;
  zero_margins.decision_margin = 0.0;
  zero_margins.pair_penalty = 0.0;
  EXPECT_NO_THROW(SequentialDetector(cone, noise, zero_margins));
}

}  // namespace
}  // namespace rimu::fdi
