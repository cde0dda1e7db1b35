#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fdi/configuration_error.hpp"
#include "fdi/health/health_engine.hpp"
#include "tests/fdi/health_rig.hpp"

namespace rimu::fdi {
namespace {

constexpr double kSuspectHoldS = static_cast<double>(HealthEngineSettings::kSuspectHoldNs) * 1e-9;

TEST(HealthEngine, HealthyStartIsAllOkWithFullCapability) {
  Rig rig;
  const HealthStatus& s = rig.run(200);
  EXPECT_EQ(s.epoch, 200U);
  EXPECT_EQ(s.in_use, SensorSet::first(7));
  EXPECT_EQ(s.capability, FdiCapability::single_and_double);
  EXPECT_TRUE(faulty_set(s).empty());
  EXPECT_FALSE(s.changed);
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rig.sensor(k).state, SensorState::ok);
    EXPECT_EQ(rig.sensor(k).epochs_in_use, 200U);
    EXPECT_GT(rig.sensor(k).confidence, 0.5);
  }
  ASSERT_TRUE(s.specific_force_valid);
  EXPECT_NEAR(s.specific_force_mps2.z(), 9.81, 0.05);
}

TEST(HealthEngine, StaleSensorIsExcludedNotBlamedAndRecovers) {
  Rig rig;
  rig.run(10);
  rig.reading(2).status = ReadingStatus::stale;
  rig.reading(2).value_mps2 = 1e6;  // whatever a stale slot holds must not matter
  const HealthStatus& s = rig.step();
  EXPECT_TRUE(s.changed);
  EXPECT_EQ(rig.sensor(2).state, SensorState::stale);
  EXPECT_EQ(rig.sensor(2).reason, HealthReason::no_data);
  EXPECT_EQ(rig.sensor(2).since_ns, rig.time_ns());
  EXPECT_EQ(rig.sensor(2).confidence, 1.0) << "stale is observed, not inferred";
  EXPECT_FALSE(s.in_use.contains(2));
  EXPECT_EQ(s.capability, FdiCapability::single_and_double);  // six left
  rig.run(100);
  EXPECT_EQ(rig.sensor(2).state, SensorState::stale);
  EXPECT_EQ(rig.sensor(2).isolations, 0U);
  EXPECT_EQ(rig.sensor(2).epochs_stale, 101U);
  rig.reading(2).status = ReadingStatus::fresh;
  rig.step();
  EXPECT_EQ(rig.sensor(2).state, SensorState::ok);
  EXPECT_TRUE(rig.engine().status().in_use.contains(2));
}

TEST(HealthEngine, InvalidReadingsCarryTheNodesReason) {
  const std::pair<std::uint8_t, HealthReason> cases[] = {
      {kReadingNoMeasurement, HealthReason::no_measurement},
      {kReadingSaturated, HealthReason::node_saturated},
      {kReadingSelfTestFailed, HealthReason::node_self_test_failed},
      {kReadingOverTemperature, HealthReason::node_over_temperature},
      {kReadingSaturated | kReadingNoMeasurement, HealthReason::no_measurement},
  };
  for (auto [flags, reason] : cases) {
    Rig rig;
    rig.run(5);
    rig.reading(4).status = ReadingStatus::invalid;
    rig.reading(4).flags = flags;
    rig.run(30);
    EXPECT_EQ(rig.sensor(4).state, SensorState::invalid);
    EXPECT_EQ(rig.sensor(4).reason, reason) << to_string(reason);
    EXPECT_EQ(rig.sensor(4).isolations, 0U);
    EXPECT_FALSE(rig.engine().status().in_use.contains(4));
    rig.reading(4).status = ReadingStatus::fresh;
    rig.reading(4).flags = 0;
    rig.step();
    EXPECT_EQ(rig.sensor(4).state, SensorState::ok);
  }
}

TEST(HealthEngine, NonFiniteValueIsInvalidNotFaulty) {
  Rig rig;
  rig.run(5);
  rig.freeze(1);
  rig.reading(1).value_mps2 = std::numeric_limits<double>::quiet_NaN();
  rig.run(20);
  EXPECT_EQ(rig.sensor(1).state, SensorState::invalid);
  EXPECT_EQ(rig.sensor(1).reason, HealthReason::non_finite);
  EXPECT_TRUE(std::isfinite(rig.engine().status().specific_force_mps2.z()));
}

TEST(HealthEngine, MissingEpochKeepsStateAndIsCounted) {
  Rig rig;
  rig.run(5);
  rig.reading(6).status = ReadingStatus::missing;
  const HealthStatus& s = rig.step();
  EXPECT_EQ(rig.sensor(6).state, SensorState::ok);
  EXPECT_EQ(rig.sensor(6).epochs_missing, 1U);
  EXPECT_FALSE(s.in_use.contains(6));
  EXPECT_FALSE(s.changed);
}

TEST(HealthEngine, LargeSingleFaultLatchesWithinThreeEpochsUntilReset) {
  // Three, not one: a fault persists, so nothing latches on fewer than three epochs.
  Rig rig;
  rig.run(100);
  rig.bias[3] = 20 * kSigma;
  rig.step();
  rig.step();
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{}) << "two epochs do not make a persistent fault";
  const HealthStatus& s = rig.step();
  EXPECT_EQ(faulty_set(s), SensorSet{3});
  EXPECT_EQ(rig.sensor(3).reason, HealthReason::parity_single);
  EXPECT_EQ(rig.sensor(3).isolations, 1U);
  EXPECT_NEAR(rig.sensor(3).fault_estimate_mps2, 20 * kSigma, 5 * kSigma);
  EXPECT_FALSE(s.in_use.contains(3));
  EXPECT_EQ(s.capability, FdiCapability::single_and_double);  // six left
  rig.bias[3] = 0.0;
  rig.run(200);
  EXPECT_EQ(rig.sensor(3).state, SensorState::faulty) << "a latched fault must not clear itself";
  EXPECT_NEAR(rig.sensor(3).fault_estimate_mps2, 0.0, 3 * kSigma) << "the latest magnitude follows the sensor";
  ASSERT_TRUE(rig.engine().reset(3, rig.time_ns()));
  // Released but not judged until an epoch has checked it: no `ok` 1.0 without evidence.
  EXPECT_EQ(rig.sensor(3).state, SensorState::settling);
  EXPECT_EQ(rig.sensor(3).reason, HealthReason::not_judged);
  EXPECT_EQ(rig.sensor(3).confidence, 0.0);
  EXPECT_EQ(rig.sensor(3).fault_estimate_mps2, 0.0);
  rig.step();
  EXPECT_EQ(rig.sensor(3).state, SensorState::ok) << "judged again at its next fresh epoch";
  EXPECT_GT(rig.sensor(3).confidence, 0.0);
  EXPECT_TRUE(rig.engine().status().in_use.contains(3));
  rig.run(200);
  EXPECT_EQ(rig.sensor(3).state, SensorState::ok);
  rig.bias[3] = 20 * kSigma;
  rig.run(3);
  EXPECT_EQ(rig.sensor(3).state, SensorState::faulty);
  EXPECT_EQ(rig.sensor(3).isolations, 2U);
  EXPECT_FALSE(rig.engine().reset(7, 0));
  EXPECT_FALSE(rig.engine().reset(-1, 0));
}

// A configuration reload builds a new engine; the latched fault, its reason and the counts
// go on in it, under the new settings.
TEST(HealthEngine, CarryOverKeepsTheLatchedFaultInANewEngine) {
  Rig rig;
  rig.run(100);
  rig.bias[3] = 20 * kSigma;
  rig.run(3);
  ASSERT_EQ(rig.sensor(3).state, SensorState::faulty);
  rig.bias[3] = 0.0;
  const HealthStatus before = rig.engine().status();

  HealthEngineSettings other;
  other.detector = DetectorKind::modified_epsa;
  rig.engine() = HealthEngine(rig.geometry(), NoiseModel::uniform(7, kSigma), other);
  ASSERT_TRUE(rig.engine().carry_over(before));
  EXPECT_EQ(rig.sensor(3).state, SensorState::faulty);
  const HealthStatus& s = rig.run(200);
  EXPECT_EQ(s.detector, DetectorKind::modified_epsa);
  EXPECT_EQ(faulty_set(s), SensorSet{3}) << "the reload must not release the fault, nor blame another";
  EXPECT_EQ(rig.sensor(3).reason, HealthReason::parity_single);
  EXPECT_EQ(rig.sensor(3).since_ns, before.sensors[3].since_ns);
  EXPECT_EQ(rig.sensor(3).isolations, 1U);
  EXPECT_EQ(s.isolations_total, before.isolations_total);
  EXPECT_FALSE(s.in_use.contains(3));
  EXPECT_EQ(s.epoch, before.epoch + 200) << "the epoch count goes on";
  EXPECT_EQ(rig.sensor(0).epochs_in_use, before.sensors[0].epochs_in_use + 200);

  HealthEngine five(Geometry::cone(5), NoiseModel::uniform(5, kSigma), {});
  EXPECT_FALSE(five.carry_over(before)) << "7 sensors into 5";
  EXPECT_EQ(five.status().epoch, 0U);
}

// A suspect is the last judgement made; the new engine keeps it, and its hold, until its own
// epochs have judged the sensor healthy for the hold time (it used to become `ok` at confidence 1
// on the first epoch, evidence nobody had).
TEST(HealthEngine, CarryOverKeepsASuspectUntilTheNextEpochsJudgeIt) {
  Rig rig;
  rig.run(100);
  HealthStatus before = rig.engine().status();
  SensorHealth& earlier = before.sensors[2];
  earlier.state = SensorState::suspect;
  earlier.reason = HealthReason::parity_single;
  earlier.confidence = 0.4;

  rig.engine() = HealthEngine(rig.geometry(), NoiseModel::uniform(7, kSigma), {});
  ASSERT_TRUE(rig.engine().carry_over(before));
  EXPECT_EQ(rig.sensor(2).state, SensorState::suspect);
  EXPECT_EQ(rig.sensor(2).reason, HealthReason::parity_single);
  EXPECT_DOUBLE_EQ(rig.sensor(2).confidence, 0.4);

  rig.run(1);
  EXPECT_EQ(rig.sensor(2).state, SensorState::suspect) << "the hold goes on through a reload";
  EXPECT_GT(rig.sensor(2).confidence, 0.4) << "the confidence is this epoch's judgement";
  rig.run(static_cast<int>(kSuspectHoldS / 0.01));
  EXPECT_EQ(rig.sensor(2).state, SensorState::ok) << "healthy data for the hold time clears it";
}

// Under motion the detector names a sensor for a few epochs, lets go and names it again while a
// manoeuvre lasts; an integrator reads each entry into `suspect` as an event. Evidence that comes
// back within the hold time is one episode, at 100 Hz and at 1 kHz alike (the hold is a time),
// and the sensor is `ok` again once the evidence has been gone for the hold time.
TEST(HealthEngine, ASuspectIsHeldThroughRecurringEvidenceAsOneEpisode) {
  for (const std::int64_t period_ns : {std::int64_t{10'000'000}, std::int64_t{1'000'000}}) {
    Rig rig({}, 3, period_ns);
    const int per_second = static_cast<int>(1'000'000'000 / period_ns);
    rig.run(per_second);
    int episodes = 0;
    SensorState last = rig.sensor(2).state;
    std::int64_t first_named_ns = 0;
    std::int64_t last_named_ns = 0;
    auto step = [&] {
      rig.step();
      const SensorHealth& h = rig.sensor(2);
      if (h.state == SensorState::suspect && last != SensorState::suspect) ++episodes;
      if (rig.engine().last_sequential_decision().suspects.contains(2)) {
        if (first_named_ns == 0) first_named_ns = rig.time_ns();
        last_named_ns = rig.time_ns();
      }
      last = h.state;
      ASSERT_NE(h.state, SensorState::faulty);
    };
    // Ten one-epoch spikes of 30 sigma on sensor 3, 0.2 s apart: detected, never isolated.
    for (int spike = 0; spike < 10; ++spike) {
      rig.bias[2] = 30 * kSigma;
      step();
      rig.bias[2] = 0.0;
      for (int e = 1; e < per_second / 5; ++e) step();
    }
    ASSERT_GT(first_named_ns, 0) << "the spikes are seen";
    EXPECT_EQ(episodes, 1) << "period " << period_ns << " ns";
    std::int64_t cleared_ns = 0;
    for (int e = 0; e < 2 * per_second && cleared_ns == 0; ++e) {
      step();
      if (rig.sensor(2).state == SensorState::ok) cleared_ns = rig.time_ns();
    }
    EXPECT_EQ(episodes, 1) << "period " << period_ns << " ns";
    ASSERT_GT(cleared_ns, 0) << "period " << period_ns << " ns: still suspect 2 s after the evidence";
    const double held_s = static_cast<double>(cleared_ns - last_named_ns) * 1e-9;
    EXPECT_GE(held_s, kSuspectHoldS) << "period " << period_ns << " ns";
    EXPECT_LE(held_s, kSuspectHoldS + static_cast<double>(period_ns) * 1.5e-9) << "period " << period_ns << " ns";
  }
}

TEST(HealthEngine, DoubleFaultThenReconfigurationDownToNoFdi) {
  Rig rig;
  rig.run(100);
  rig.bias[0] = 15 * kSigma;
  rig.bias[3] = 15 * kSigma;
  rig.run(50);
  const HealthStatus& s = rig.engine().status();
  ASSERT_EQ(faulty_set(s), (SensorSet{0, 3}));
  EXPECT_EQ(rig.sensor(0).reason, HealthReason::parity_double);
  EXPECT_EQ(s.capability, FdiCapability::single_only);
  EXPECT_EQ(s.in_use.size(), 5);

  // Five sensors still isolate a single fault.
  rig.bias[5] = 20 * kSigma;
  rig.run(50);
  ASSERT_EQ(faulty_set(s), (SensorSet{0, 3, 5}));
  EXPECT_EQ(s.capability, FdiCapability::detection_only);
  EXPECT_FALSE(s.fault_present_not_isolable);

  // Four: a fault is seen but cannot be located.
  rig.bias[1] = 30 * kSigma;
  rig.run(20);
  EXPECT_EQ(faulty_set(s), (SensorSet{0, 3, 5}));
  EXPECT_TRUE(s.fault_present_not_isolable);
  EXPECT_EQ(rig.sensor(1).state, SensorState::ok);

  // Three: no redundancy at all.
  rig.bias[1] = 0.0;
  rig.reading(6).status = ReadingStatus::stale;
  rig.run(5);
  EXPECT_EQ(s.capability, FdiCapability::none);
  EXPECT_FALSE(s.fault_present_not_isolable);
  ASSERT_TRUE(s.specific_force_valid);
  EXPECT_NEAR(s.specific_force_mps2.z(), 9.81, 0.1);
}

TEST(HealthEngine, SecondDoubleFaultAfterAFirstIsReportedNotIsolable) {
  Rig rig;
  rig.run(100);
  rig.bias[1] = 15 * kSigma;
  rig.bias[4] = 15 * kSigma;
  rig.run(60);
  ASSERT_EQ(faulty_set(rig.engine().status()), (SensorSet{1, 4}));
  rig.bias[0] = 25 * kSigma;
  rig.bias[2] = -25 * kSigma;
  rig.run(60);
  const HealthStatus& s = rig.engine().status();
  EXPECT_EQ(faulty_set(s), (SensorSet{1, 4})) << "five sensors cannot locate a double fault";
  EXPECT_TRUE(s.fault_present_not_isolable);
}

TEST(HealthEngine, StuckSensorOnStaticVehicleIsCaughtByFlatLine) {
  HealthEngineSettings settings;
  settings.flat_line_epochs = 40;
  Rig rig(settings);
  rig.run(50);
  rig.freeze(5);  // keeps sending its last value, which is perfectly plausible
  rig.run(38);
  EXPECT_NE(rig.sensor(5).state, SensorState::faulty);
  rig.run(3);
  EXPECT_EQ(rig.sensor(5).state, SensorState::faulty);
  EXPECT_EQ(rig.sensor(5).reason, HealthReason::flat_line);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{5});
}

TEST(HealthEngine, StuckSensorDuringMotionIsCaughtByParity) {
  HealthEngineSettings settings;
  settings.flat_line_epochs = 0;  // parity alone
  Rig rig(settings);
  rig.run(50);
  rig.freeze(2);
  rig.run(150);  // the rig's specific force swings by 0.3 m/s^2 over ~300 epochs
  EXPECT_EQ(rig.sensor(2).state, SensorState::faulty);
  EXPECT_EQ(rig.sensor(2).reason, HealthReason::parity_single);
  EXPECT_EQ(faulty_set(rig.engine().status()), SensorSet{2});
}

TEST(HealthEngine, HealthyNoiseNeverIsolatesOverManyEpochs) {
  Rig rig({}, 99);
  std::uint64_t changes = 0;
  for (int e = 0; e < 50'000; ++e) changes += rig.step().changed;
  EXPECT_TRUE(faulty_set(rig.engine().status()).empty());
  EXPECT_EQ(rig.engine().status().isolations_total, 0U);
  // Suspicion may come and go, but rarely: the detection threshold is set for 1e-8 per epoch.
  EXPECT_LT(changes, 50U);
}

TEST(HealthEngine, PersistenceRuleForPaperMethods) {
  for (DetectorKind kind : {DetectorKind::epsa, DetectorKind::modified_epsa}) {
    HealthEngineSettings settings;
    settings.detector = kind;
    settings.persistence_k = 3;
    settings.persistence_n = 5;
    Rig rig(settings);
    rig.run(20);
    // A one-epoch spike is named once: not enough.
    rig.bias[2] = 50 * kSigma;
    rig.step();
    rig.bias[2] = 0.0;
    rig.run(10);
    EXPECT_NE(rig.sensor(2).state, SensorState::faulty) << to_string(kind);
    rig.bias[2] = 50 * kSigma;
    rig.run(2);
    EXPECT_EQ(rig.sensor(2).state, SensorState::suspect) << to_string(kind);
    rig.step();
    EXPECT_EQ(rig.sensor(2).state, SensorState::faulty) << to_string(kind);
    EXPECT_EQ(rig.sensor(2).since_ns, rig.time_ns());
  }
}

TEST(HealthEngine, SpecificForceIgnoresTheFaultySensor) {
  Rig rig;
  rig.run(20);
  rig.bias[0] = 1.0;  // a hundred sigma
  rig.run(5);
  const HealthStatus& s = rig.engine().status();
  ASSERT_EQ(faulty_set(s), SensorSet{0});
  EXPECT_NEAR(s.specific_force_mps2.z(), 9.81, 0.05);
  EXPECT_TRUE(s.specific_force_covariance.isApprox(s.specific_force_covariance.transpose()));
  EXPECT_GT(s.specific_force_covariance(0, 0), kSigma * kSigma * 3.0 / 7.0) << "fewer sensors, larger covariance";
}

TEST(HealthEngine, RefusesBadSettingsAndReadingCounts) {
  const Geometry g = Geometry::cone();
  const NoiseModel noise = NoiseModel::uniform(7, kSigma);
  auto error_of = [&](HealthEngineSettings s) -> std::string {
    try {
      HealthEngine e(g, noise, s);
    } catch (const ConfigurationError& e) {
      return e.what();
    }
    return "<none>";
  };
  HealthEngineSettings s;
  s.persistence_k = 6;
  EXPECT_THAT(error_of(s), ::testing::HasSubstr("persistence k = 6"));
  s = {};
  s.persistence_n = 65;
  EXPECT_THAT(error_of(s), ::testing::HasSubstr("persistence n = 65"));
  s = {};
  s.flat_line_epochs = 1;
  EXPECT_THAT(error_of(s), ::testing::HasSubstr("flat-line"));
  s = {};
  s.sequential.false_detection_per_epoch = 0.0;
  EXPECT_THAT(error_of(s), ::testing::HasSubstr("outside (0, 1)"));
  s = {};
  s.sequential.decision_margin = -1.0;
  EXPECT_THAT(error_of(s), ::testing::HasSubstr("margin"));

  HealthEngine engine(g, noise, {});
  const std::vector<SensorReading> six(6);
  EXPECT_THROW(engine.update(0, six), std::invalid_argument);
}

TEST(HealthNames, RoundTripAndAreStable) {
  EXPECT_EQ(to_string(SensorState::suspect), "suspect");
  EXPECT_EQ(to_string(HealthReason::flat_line), "flat_line");
  EXPECT_EQ(to_string(HealthReason::bias_drift), "bias_drift");
  EXPECT_EQ(to_string(FdiCapability::detection_only), "detection_only");
  for (DetectorKind k : {DetectorKind::epsa, DetectorKind::modified_epsa, DetectorKind::sequential}) {
    DetectorKind parsed{};
    ASSERT_TRUE(parse_detector_kind(to_string(k), parsed));
    EXPECT_EQ(parsed, k);
  }
  DetectorKind unused{};
  EXPECT_FALSE(parse_detector_kind("cusum", unused));
}

}  // namespace
}  // namespace rimu::fdi
