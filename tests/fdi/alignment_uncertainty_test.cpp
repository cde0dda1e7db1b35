// The per-epoch uncertainty the timestamp alignment adds (SensorReading::alignment_sigma_mps2)
// in the sequential detector and the health engine, black-box: weighed exactly, an epoch
// that the alignment swamps is weak evidence, artefacts of an epoch or two never latch, and
// a latched sensor's fault magnitude is right under motion with an honest uncertainty.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "fdi/extended_parity_space.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/health/sequential_detector.hpp"

namespace rimu::fdi {
namespace {

constexpr double kSensorSigma_mps2 = 0.01;  // m/s^2
constexpr int kConeSensors = 7;
constexpr std::int64_t kPeriodNs = 10'000'000;  // 100 Hz

// A vehicle circling at 1 Hz with 2 m/s^2 of horizontal specific force: 0.13 m/s^2 of change
// between epochs, 13 sigma, which a magnitude taken against the previous epoch's specific
// force would carry.
Eigen::Vector3d circling(std::int64_t epoch, double amplitude_mps2) {
  const double t = static_cast<double>(epoch) * 0.01;
  const double phase = 2.0 * std::numbers::pi * t;
  return {amplitude_mps2 * std::sin(phase), amplitude_mps2 * std::cos(phase), 9.81};
}

// Sensors of the cone with noise, faults, and an alignment error drawn with the sigma the
// reading reports (timing error times the signal's slope, as the aligner estimates it).
class AlignedRig {
 public:
  explicit AlignedRig(std::uint64_t seed, double amplitude_mps2 = 2.0, HealthEngineSettings settings = {})
      : geometry_(Geometry::cone()),
        engine_(geometry_, NoiseModel::uniform(kConeSensors, kSensorSigma_mps2), settings),
        rng_(seed),
        readings_(kConeSensors),
        amplitude_(amplitude_mps2) {}

  const HealthStatus& step() {
    ++epoch_;
    const Eigen::Vector3d x = circling(epoch_, amplitude_);
    const Eigen::Vector3d slope = (circling(epoch_ + 1, amplitude_) - circling(epoch_ - 1, amplitude_)) / 0.02;
    for (int k = 0; k < kConeSensors; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double a = timing_error_s * std::abs(geometry_.axis(k).dot(slope)) + extra_alignment_sigma[i];
      readings_[i].value_mps2 = geometry_.axis(k).dot(x) + kSensorSigma_mps2 * normal_(rng_) + a * normal_(rng_) +
                                bias[i] + unreported_error[i];
      readings_[i].alignment_sigma_mps2 = report_alignment ? a : 0.0;
    }
    return engine_.update(time_ns(), readings_);
  }
  void run(int epochs) {
    for (int e = 0; e < epochs; ++e) step();
  }
  std::int64_t time_ns() const { return epoch_ * kPeriodNs + 1'700'000'000'000'000'000; }
  const SensorHealth& sensor(int k) const { return engine_.status().sensors[static_cast<std::size_t>(k)]; }
  HealthEngine& engine() { return engine_; }

  std::array<double, kConeSensors> bias{};
  std::array<double, kConeSensors> unreported_error{};
  std::array<double, kConeSensors> extra_alignment_sigma{};
  double timing_error_s = 0.0;
  bool report_alignment = true;

 private:
  Geometry geometry_;
  HealthEngine engine_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::vector<SensorReading> readings_;
  double amplitude_;
  std::int64_t epoch_ = 0;
};

int faulty_count(const HealthStatus& s) {
  int count = 0;
  for (int k = 0; k < s.sensor_count; ++k) count += s.sensors[static_cast<std::size_t>(k)].state == SensorState::faulty;
  return count;
}

TEST(AlignmentUncertainty, TheSameAlignmentSigmaOnEverySensorIsExactlyALargerSensorSigma) {
  // R_t = (sigma^2 + a^2) I through the general path (Cholesky of V R V^T) must decide exactly
  // as the uniform path does with sigma' = sqrt(sigma^2 + a^2): the statistics reduce to the
  // plain windowed means' when R is constant.
  const Geometry geometry = Geometry::cone();
  constexpr double kAlignment = 0.02;
  const double total = std::hypot(kSensorSigma_mps2, kAlignment);
  ExtendedParitySpace core(geometry, NoiseModel::uniform(kConeSensors, total), EpsaSettings{Method::epsa});
  SequentialDetector plain(geometry, NoiseModel::uniform(kConeSensors, total), {});
  SequentialDetector weighed(geometry, NoiseModel::uniform(kConeSensors, kSensorSigma_mps2), {});
  const std::array<double, kConeSensors> alignment = {kAlignment, kAlignment, kAlignment, kAlignment,
                                                      kAlignment, kAlignment, kAlignment};
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::vector<double> values(kConeSensors);
  EpochResult result;
  int isolations = 0;
  for (int e = 0; e < 600; ++e) {
    const Eigen::Vector3d x = circling(e, 1.0);
    for (int k = 0; k < kConeSensors; ++k) {
      double fault = 0.0;
      if (e >= 100 && e < 300 && k == 2) fault = 3.0 * total;                     // a single fault
      if (e >= 350 && (k == 0 || k == 3)) fault = (k == 0 ? 3.0 : -3.0) * total;  // then a pair
      values[static_cast<std::size_t>(k)] = geometry.axis(k).dot(x) + total * normal(rng) + fault;
    }
    core.evaluate(EpochInput{values, SensorSet::first(kConeSensors)}, result);
    // The residuals are the same numbers in both (whitening 1 with uniform sigmas).
    const SequentialDecision a = plain.update(SensorSet::first(kConeSensors), core.whitened_residuals());
    const SequentialDecision& b =
        weighed.update(SensorSet::first(kConeSensors), core.whitened_residuals(), 1.0, alignment);
    ASSERT_EQ(a.detected, b.detected) << "epoch " << e;
    ASSERT_EQ(a.isolate, b.isolate) << "epoch " << e;
    ASSERT_EQ(a.suspects, b.suspects) << "epoch " << e;
    ASSERT_EQ(a.window_epochs, b.window_epochs) << "epoch " << e;
    for (int k = 0; k < kConeSensors; ++k) {
      const auto i = static_cast<std::size_t>(k);
      EXPECT_NEAR(a.evidence[i], b.evidence[i], 1e-9 * (1.0 + a.evidence[i])) << "epoch " << e;
      EXPECT_NEAR(a.fault_estimate_mps2[i], b.fault_estimate_mps2[i], 1e-12) << "epoch " << e;
      EXPECT_NEAR(a.fault_sigma_mps2[i], b.fault_sigma_mps2[i], 1e-12) << "epoch " << e;
    }
    isolations += !a.isolate.empty();
  }
  EXPECT_GT(isolations, 0) << "the comparison must include isolating epochs";
}

TEST(AlignmentUncertainty, WeighedByItsSigmaHealthyDataDetectsNoMoreThanChiSquareAllows) {
  // Alignment errors of 0 to 8 sigma, different per sensor and epoch. Weighed, the detection
  // rate stays within the configured false-detection probability; taken as sensor noise, the
  // same data is a fault most of the time.
  const Geometry geometry = Geometry::cone();
  SequentialSettings loose;
  loose.false_detection_per_epoch = 0.05;
  ExtendedParitySpace core(geometry, NoiseModel::uniform(kConeSensors, kSensorSigma_mps2), EpsaSettings{Method::epsa});
  SequentialDetector weighed(geometry, NoiseModel::uniform(kConeSensors, kSensorSigma_mps2), loose);
  SequentialDetector ignorant(geometry, NoiseModel::uniform(kConeSensors, kSensorSigma_mps2), loose);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> share(0.0, 8.0);
  std::vector<double> values(kConeSensors);
  std::array<double, kConeSensors> alignment{};
  EpochResult result;
  constexpr int kEpochs = 20000;
  int weighed_detections = 0;
  int ignorant_detections = 0;
  for (int e = 0; e < kEpochs; ++e) {
    const Eigen::Vector3d x = circling(e, 2.0);
    for (int k = 0; k < kConeSensors; ++k) {
      const auto i = static_cast<std::size_t>(k);
      alignment[i] = kSensorSigma_mps2 * share(rng) * (e % 100 < 30 ? 1.0 : 0.0);  // bursts, as in a manoeuvre
      values[i] = geometry.axis(k).dot(x) + kSensorSigma_mps2 * normal(rng) + alignment[i] * normal(rng);
    }
    core.evaluate(EpochInput{values, SensorSet::first(kConeSensors)}, result);
    weighed_detections +=
        weighed.update(SensorSet::first(kConeSensors), core.whitened_residuals(), 1.0, alignment).detected;
    ignorant_detections += ignorant.update(SensorSet::first(kConeSensors), core.whitened_residuals()).detected;
  }
  EXPECT_GT(weighed_detections, 0);
  EXPECT_LT(weighed_detections, static_cast<int>(0.05 * kEpochs));
  EXPECT_GT(ignorant_detections, static_cast<int>(0.25 * kEpochs));
}

TEST(AlignmentUncertainty, AnArtefactOfOneOrTwoEpochsNeverLatches) {
  // A landing shock the alignment under-reports: 30 sigma on one sensor for one or two epochs,
  // every half second for a minute. Detected, suspect, never faulty.
  AlignedRig rig(7, 0.5);
  rig.run(100);
  int detected = 0;
  for (int burst = 0; burst < 120; ++burst) {
    const int k = burst % kConeSensors;
    const int length = 1 + burst % 2;
    for (int e = 0; e < length; ++e) {
      rig.unreported_error[static_cast<std::size_t>(k)] = (burst % 3 == 0 ? -30.0 : 30.0) * kSensorSigma_mps2;
      rig.step();
      detected += rig.engine().last_sequential_decision().detected;
    }
    rig.unreported_error.fill(0.0);
    rig.run(50 - length);
    ASSERT_EQ(faulty_count(rig.engine().status()), 0) << "burst " << burst;
  }
  EXPECT_GT(detected, 100) << "the bursts are seen, only not taken for faults";
}

TEST(AlignmentUncertainty, AnArtefactLastingTensOfEpochsUnderMotionNeverLatches) {
  // What latched healthy sensors on the real flights (docs/fdi.md section 8): under motion
  // (the alignment reporting sigma on every sensor) an error it under-reports, 3 sigma on one
  // sensor for a quarter of a second, consistent over its epochs like a bias. Every 2 s for a
  // minute, on each sensor in turn: weak evidence (`dynamics`), never faulty.
  AlignedRig rig(31);
  rig.extra_alignment_sigma.fill(kSensorSigma_mps2);
  rig.run(100);
  int suspect_dynamics = 0;
  for (int burst = 0; burst < 30; ++burst) {
    const int k = burst % kConeSensors;
    rig.unreported_error[static_cast<std::size_t>(k)] = (burst % 2 == 0 ? 3.0 : -3.0) * kSensorSigma_mps2;
    for (int e = 0; e < 25; ++e) {
      rig.step();
      suspect_dynamics += rig.sensor(k).state == SensorState::suspect && rig.sensor(k).reason == HealthReason::dynamics;
    }
    rig.unreported_error.fill(0.0);
    rig.run(175);
    ASSERT_EQ(faulty_count(rig.engine().status()), 0) << "burst " << burst;
  }
  EXPECT_GT(suspect_dynamics, 0) << "the artefacts are seen, as weak evidence";
}

TEST(AlignmentUncertainty, AFaultThatPersistsUnderMotionIsStillIsolatedWithinASecond) {
  for (std::uint64_t seed : {32U, 33U, 34U}) {
    AlignedRig rig(seed);
    rig.extra_alignment_sigma.fill(kSensorSigma_mps2);
    rig.run(100);
    rig.bias[2] = 8.0 * kSensorSigma_mps2;
    int epochs = 0;
    while (rig.sensor(2).state != SensorState::faulty && epochs < 200) {
      rig.step();
      ++epochs;
    }
    EXPECT_LE(epochs, 100) << "seed " << seed;
    EXPECT_EQ(faulty_count(rig.engine().status()), 1);
  }
}

// Weak evidence while the vehicle moves: a 4 sigma bias on windows the alignment hardly weighs
// (0.3 sigma reported on every sensor: the vehicle moves, the windows are not dynamic) waits
// for a second of confirmation; the same bias with nothing reported (a vehicle at rest, as the
// aligner reports it) latches as soon as the windows isolate it.
int epochs_to_latch_a_weak_bias(std::uint64_t seed, double reported_sigma_mps2) {
  AlignedRig rig(seed, 0.0);
  rig.extra_alignment_sigma.fill(reported_sigma_mps2);
  rig.run(100);
  rig.bias[2] = 4.0 * kSensorSigma_mps2;
  int epochs = 0;
  while (rig.sensor(2).state != SensorState::faulty && epochs < 400) {
    rig.step();
    ++epochs;
  }
  EXPECT_EQ(faulty_count(rig.engine().status()), 1) << "seed " << seed;
  return epochs;
}

TEST(AlignmentUncertainty, AWeakFaultWhileTheVehicleMovesIsConfirmedForASecond) {
  for (std::uint64_t seed : {41U, 42U, 43U}) {
    const int moving = epochs_to_latch_a_weak_bias(seed, 0.3 * kSensorSigma_mps2);
    const int at_rest = epochs_to_latch_a_weak_bias(seed, 0.0);
    EXPECT_LT(at_rest, 60) << "seed " << seed;
    EXPECT_GE(moving, 100) << "seed " << seed << ": a second of confirmation";
    EXPECT_LE(moving, 200) << "seed " << seed << ": issue 14's 2 s for 5 sigma";
  }
}

TEST(AlignmentUncertainty, ATenSigmaStepIsStillIsolatedWithinThreeEpochs) {
  for (std::uint64_t seed : {8U, 9U, 10U}) {
    AlignedRig rig(seed);
    rig.timing_error_s = 50e-6;
    rig.run(100);
    rig.bias[4] = 10.0 * kSensorSigma_mps2;
    int epochs = 0;
    while (rig.sensor(4).state != SensorState::faulty && epochs < 10) {
      rig.step();
      ++epochs;
    }
    EXPECT_LE(epochs, 3) << "seed " << seed;
    EXPECT_EQ(faulty_count(rig.engine().status()), 1);
  }
}

TEST(AlignmentUncertainty, AnEpochTheAlignmentSwampsIsWeakEvidenceWithReasonDynamics) {
  // 30 sigma of alignment uncertainty on sensor 2 for a second, honestly reported: the
  // sensor stays in use and is not blamed; HEALTH says why its evidence is weak.
  AlignedRig rig(11, 0.5);
  rig.run(100);
  rig.extra_alignment_sigma[1] = 30.0 * kSensorSigma_mps2;
  for (int e = 0; e < 100; ++e) {
    const HealthStatus& s = rig.step();
    ASSERT_EQ(faulty_count(s), 0) << "epoch " << e;
    EXPECT_TRUE(s.sensors[1].in_use);
    EXPECT_EQ(s.sensors[1].reason, HealthReason::dynamics);
    EXPECT_NE(s.sensors[1].state, SensorState::faulty);
    EXPECT_EQ(s.sensors[0].reason, HealthReason::none);
  }
  rig.extra_alignment_sigma[1] = 0.0;
  rig.run(5);
  EXPECT_EQ(rig.sensor(1).reason, HealthReason::none);
  EXPECT_EQ(rig.sensor(1).state, SensorState::ok);
}

// Over many trials, the latched magnitude against the injected one in units of its own sigma:
// the estimate is right (|z| < 2 in about 95 %) and its sigma honest (z's rms near 1).
void expect_fault_magnitude_within_its_sigma(double amplitude_mps2, double timing_error_s) {
  constexpr int kTrials = 40;
  int within_two = 0;
  double sum_sq = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    AlignedRig rig(100 + static_cast<std::uint64_t>(trial), amplitude_mps2);
    rig.timing_error_s = timing_error_s;
    rig.run(100);
    const double truth = (trial % 2 == 0 ? 8.0 : -8.0) * kSensorSigma_mps2;
    const int k = trial % kConeSensors;
    rig.bias[static_cast<std::size_t>(k)] = truth;
    rig.run(100 + trial);
    const SensorHealth& h = rig.sensor(k);
    ASSERT_EQ(h.state, SensorState::faulty) << "trial " << trial;
    ASSERT_GT(h.fault_sigma_mps2, 0.0);
    const double z = (h.fault_estimate_mps2 - truth) / h.fault_sigma_mps2;
    EXPECT_LT(std::abs(z), 4.0) << "trial " << trial << ": " << h.fault_estimate_mps2 << " +- " << h.fault_sigma_mps2;
    within_two += std::abs(z) < 2.0;
    sum_sq += z * z;
  }
  EXPECT_GE(within_two, 34) << "of " << kTrials;
  const double rms = std::sqrt(sum_sq / kTrials);
  EXPECT_GT(rms, 0.6);
  EXPECT_LT(rms, 1.4);
}

TEST(AlignmentUncertainty, FaultMagnitudeUnderMotionIsWithinTwoSigmaOfTheTruth) {
  expect_fault_magnitude_within_its_sigma(2.0, 1e-3);
}

TEST(AlignmentUncertainty, FaultMagnitudeAtRestIsWithinTwoSigmaOfTheTruth) {
  expect_fault_magnitude_within_its_sigma(0.0, 0.0);
}

TEST(AlignmentUncertainty, OnsetIsTheIsolatingWindowsFirstEpoch) {
  // A 3 sigma fault needs tens of epochs; the onset reported is when it began, not when it
  // was isolated.
  int checked = 0;
  for (std::uint64_t seed : {20U, 21U, 22U, 23U}) {
    AlignedRig rig(seed, 0.5);
    rig.run(100);
    rig.bias[3] = 3.0 * kSensorSigma_mps2;
    rig.step();
    const std::int64_t began = rig.time_ns();
    int epochs = 1;
    while (rig.sensor(3).state != SensorState::faulty && epochs < 64) {
      rig.step();
      ++epochs;
    }
    if (rig.sensor(3).state != SensorState::faulty) continue;
    ++checked;
    const SensorHealth& h = rig.sensor(3);
    EXPECT_GT(h.since_ns, h.onset_ns);
    EXPECT_LE(std::abs(h.onset_ns - began), 3 * kPeriodNs + (epochs / 4) * kPeriodNs)
        << "isolated after " << epochs << " epochs";
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
}  // namespace rimu::fdi
