// What each HEALTH field claims, held to the engine (docs/protocol.md, "What the sensor
// fields mean"): `confidence` is the belief in what `state` says, a sensor never judged is
// `settling`, a suspect names the hypothesis against it, and `last_class` names the kind of
// decision that isolated.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fdi/health/health_engine.hpp"
#include "tests/fdi/health_rig.hpp"

namespace rimu::fdi {
namespace {

TEST(HealthSemantics, NeverJudgedIsSettlingWithNoConfidence) {
  Rig rig;
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rig.sensor(k).state, SensorState::settling) << "before any epoch, sensor " << k;
    EXPECT_EQ(rig.sensor(k).reason, HealthReason::not_judged);
    EXPECT_EQ(rig.sensor(k).confidence, 0.0);
  }
  // An epoch in which no value reaches FDI judges nothing either.
  for (int k = 0; k < 7; ++k) rig.reading(k).status = ReadingStatus::missing;
  const HealthStatus& s = rig.step();
  EXPECT_EQ(s.capability, FdiCapability::settling);
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rig.sensor(k).state, SensorState::settling);
    EXPECT_EQ(rig.sensor(k).confidence, 0.0);
    EXPECT_FALSE(rig.sensor(k).in_use);
  }
  for (int k = 0; k < 7; ++k) rig.reading(k).status = ReadingStatus::fresh;
  rig.step();
  EXPECT_EQ(rig.engine().status().capability, FdiCapability::single_and_double);
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rig.sensor(k).state, SensorState::ok) << "judged once values arrive, sensor " << k;
    EXPECT_GT(rig.sensor(k).confidence, 0.5);
  }
}

// The first seconds of a live start: frames arrive while the clock models settle. That is
// neither stale nor a loss of redundancy.
TEST(HealthSemantics, ClockSettlingIsSettlingNotStaleAndTheCapabilitySaysWhy) {
  Rig rig;
  for (int k = 0; k < 7; ++k) rig.reading(k).status = ReadingStatus::settling;
  const HealthStatus& start = rig.step();
  EXPECT_EQ(start.capability, FdiCapability::settling);
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rig.sensor(k).state, SensorState::settling);
    EXPECT_EQ(rig.sensor(k).reason, HealthReason::clock_settling);
    EXPECT_EQ(rig.sensor(k).epochs_stale, 0U);
  }
  for (int k = 0; k < 5; ++k) rig.reading(k).status = ReadingStatus::fresh;
  rig.step();
  EXPECT_EQ(rig.engine().status().capability, FdiCapability::settling) << "five in use, two settling";
  EXPECT_EQ(rig.sensor(0).state, SensorState::ok);
  EXPECT_EQ(rig.sensor(6).state, SensorState::settling);
  for (int k = 5; k < 7; ++k) rig.reading(k).status = ReadingStatus::fresh;
  rig.step();
  EXPECT_EQ(rig.engine().status().capability, FdiCapability::single_and_double);
  // A node rebooting while six others are in use costs nothing: the capability stays.
  rig.reading(6).status = ReadingStatus::settling;
  rig.step();
  EXPECT_EQ(rig.sensor(6).state, SensorState::settling);
  EXPECT_EQ(rig.engine().status().capability, FdiCapability::single_and_double);
}

TEST(HealthSemantics, ALatchedFaultWithStrongEvidenceIsAConfidentFaulty) {
  Rig rig;
  rig.run(100);
  rig.bias[3] = 20 * kSigma;
  rig.run(3);
  ASSERT_EQ(rig.sensor(3).state, SensorState::faulty);
  EXPECT_GT(rig.sensor(3).confidence, 0.99);
  rig.run(100);
  EXPECT_GT(rig.sensor(3).confidence, 0.99) << "the latch keeps the isolating decision's belief";
  EXPECT_EQ(rig.engine().status().last_isolation, IsolationClass::sequential_single);
}

// Rising evidence: a pair 1-2 at F/N 3, slow to isolate because of its twin 3-7 (docs/fdi.md
// section 4). While the evidence builds, the faulty sensors are in use with less belief in
// their health than the healthy ones, a suspect's reason is the hypothesis naming it (one
// sensor or a pair; a suspect the detector no longer names is held with the reason it last
// gave), and whatever latches is a confident faulty.
TEST(HealthSemantics, RisingEvidenceLowersTheBeliefAndASuspectNamesItsHypothesis) {
  int suspect_epochs = 0;
  double faulty_belief = 0.0;
  double healthy_belief = 0.0;
  int faulty_samples = 0;
  int healthy_samples = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rig rig({}, seed);
    rig.run(200);
    // A pair with no parity twin (1-2's twin 3-7 shares its parity, and an in-use sensor's
    // belief is the parity's: there the twins' fall as far as the pair's, and the onset step's
    // range evidence, which tells them apart, latches 1-2 before its belief has fallen).
    rig.bias[0] = 3 * kSigma;
    rig.bias[3] = 3 * kSigma;
    for (int e = 0; e < 50; ++e) {
      rig.step();
      const SensorSet named = rig.engine().last_sequential_decision().suspects;
      for (int k = 0; k < 7; ++k) {
        const SensorHealth& h = rig.sensor(k);
        if (h.state == SensorState::suspect) {
          ++suspect_epochs;
          if (named.contains(k)) {
            EXPECT_EQ(h.reason, named.size() >= 2 ? HealthReason::parity_double : HealthReason::parity_single)
                << "seed " << seed << " epoch " << e << " sensor " << k + 1;
          } else {
            EXPECT_THAT(h.reason, ::testing::AnyOf(HealthReason::parity_double, HealthReason::parity_single))
                << "held: seed " << seed << " epoch " << e << " sensor " << k + 1;
          }
        }
        if (h.state == SensorState::ok) {
          EXPECT_EQ(h.reason, HealthReason::none);
        }
        if (h.state == SensorState::faulty) {
          EXPECT_GT(h.confidence, 0.99) << "seed " << seed << " sensor " << k + 1;
        }
        if (!h.in_use) continue;
        (k == 0 || k == 3 ? faulty_belief : healthy_belief) += h.confidence;
        ++(k == 0 || k == 3 ? faulty_samples : healthy_samples);
      }
    }
  }
  EXPECT_GT(suspect_epochs, 0) << "evidence that builds over tens of epochs shows as suspect first";
  ASSERT_GT(faulty_samples, 0);
  ASSERT_GT(healthy_samples, 0);
  EXPECT_LT(faulty_belief / faulty_samples, healthy_belief / healthy_samples - 0.1)
      << "the faulty sensors in use are believed healthy less than the healthy ones";
}

TEST(HealthSemantics, StaleAndInvalidAreObservedSoTheirBeliefIsFull) {
  Rig rig;
  rig.run(10);
  rig.reading(1).status = ReadingStatus::stale;
  rig.reading(4).status = ReadingStatus::invalid;
  rig.reading(4).flags = kReadingSaturated;
  rig.step();
  EXPECT_EQ(rig.sensor(1).state, SensorState::stale);
  EXPECT_EQ(rig.sensor(1).confidence, 1.0);
  EXPECT_EQ(rig.sensor(4).state, SensorState::invalid);
  EXPECT_EQ(rig.sensor(4).confidence, 1.0);
  EXPECT_FALSE(rig.sensor(1).in_use);
}

TEST(HealthSemantics, SinceIsTheIsolationTime) {
  Rig rig;
  rig.run(50);
  rig.bias[5] = 30 * kSigma;
  std::int64_t isolated_at = 0;
  for (int e = 0; e < 5 && isolated_at == 0; ++e) {
    const HealthStatus& s = rig.step();
    if (s.isolated_this_epoch.contains(5)) isolated_at = s.time_ns;
  }
  ASSERT_NE(isolated_at, 0);
  rig.run(20);
  EXPECT_EQ(rig.sensor(5).since_ns, isolated_at);
}

TEST(HealthSemantics, LastClassNamesTheKindOfDecision) {
  {
    Rig rig;
    rig.run(50);
    rig.bias[0] = 40 * kSigma;
    rig.bias[3] = -40 * kSigma;
    rig.run(10);
    ASSERT_EQ(faulty_set(rig.engine().status()), (SensorSet{0, 3}));
    EXPECT_EQ(rig.engine().status().last_isolation, IsolationClass::sequential_pair);
    EXPECT_EQ(rig.sensor(0).reason, HealthReason::parity_double);
  }
  {
    HealthEngineSettings settings;
    settings.flat_line_epochs = 40;
    Rig rig(settings);
    rig.run(50);
    rig.freeze(5);  // as HealthEngine.StuckSensorOnStaticVehicleIsCaughtByFlatLine
    rig.run(41);
    ASSERT_EQ(rig.sensor(5).reason, HealthReason::flat_line);
    EXPECT_EQ(rig.engine().status().last_isolation, IsolationClass::flat_line);
    EXPECT_EQ(rig.sensor(5).confidence, 1.0);
  }
  {
    HealthEngineSettings settings;
    settings.detector = DetectorKind::epsa;
    Rig rig(settings);
    rig.run(20);
    rig.bias[6] = 50 * kSigma;
    rig.run(4);
    ASSERT_EQ(rig.sensor(6).state, SensorState::faulty);
    EXPECT_EQ(rig.engine().status().last_isolation, IsolationClass::fault1);
    EXPECT_GT(rig.sensor(6).confidence, 0.99) << "named in 3 of 5 epochs at the core's false-alarm rate";
  }
}

TEST(HealthSemantics, TheParityMethodFollowsTheDetector) {
  EXPECT_EQ(parity_method_of(DetectorKind::sequential), Method::epsa);
  EXPECT_EQ(parity_method_of(DetectorKind::epsa), Method::epsa);
  EXPECT_EQ(parity_method_of(DetectorKind::modified_epsa), Method::modified_epsa);
}

}  // namespace
}  // namespace rimu::fdi
