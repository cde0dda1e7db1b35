#include "tools/mc/monte_carlo.hpp"

#include <numeric>
#include <stdexcept>

#include <gtest/gtest.h>

#include "fdi/configuration_error.hpp"
#include "fdi/noise_model.hpp"
#include "tools/mc/experiments.hpp"

namespace rimu::mc {
namespace {

using fdi::FaultClass;

MonteCarloSettings settings(int threads, std::uint64_t seed = 7) {
  MonteCarloSettings s;
  s.false_alarm_probability = 0.08;
  s.threads = threads;
  s.seed = seed;
  return s;
}

const FaultScenario kPair12AtFn5{fdi::SensorSet{0, 1}, 5.0, FaultSigns::same};

TEST(MonteCarlo, ThreadCountDoesNotChangeAnyCount) {
  // 2,000 trials are four blocks, so two threads really split them.
  const auto one = MonteCarlo(settings(1)).run(kPair12AtFn5, 2000, true);
  const auto two = MonteCarlo(settings(2)).run(kPair12AtFn5, 2000, true);
  const auto three = MonteCarlo(settings(3)).run(kPair12AtFn5, 2000, true);
  EXPECT_EQ(one.psa, two.psa);
  EXPECT_EQ(one.epsa, two.epsa);
  EXPECT_EQ(one.modified_epsa, two.modified_epsa);
  EXPECT_EQ(one.modified_epsa, three.modified_epsa);
  EXPECT_EQ(one.epsa.trials, 2000);
}

TEST(MonteCarlo, SameSeedRepeatsAndAnotherSeedDiffers) {
  const auto a = MonteCarlo(settings(2, 1)).run(kPair12AtFn5, 1000, false);
  const auto b = MonteCarlo(settings(2, 1)).run(kPair12AtFn5, 1000, false);
  const auto c = MonteCarlo(settings(2, 2)).run(kPair12AtFn5, 1000, false);
  EXPECT_EQ(a.modified_epsa, b.modified_epsa);
  EXPECT_NE(a.modified_epsa, c.modified_epsa);
}

TEST(MonteCarlo, ClassCountsSumToTrialsAndIsolationsToTheClassSizes) {
  const MonteCarlo mc(settings(2));
  for (const ScenarioRow& row : run_pair_table(mc, 10.0, FaultSigns::same, 700, false)) {
    const OutcomeTally& t = row.outcome.epsa;
    EXPECT_EQ(std::accumulate(t.by_class.begin(), t.by_class.end(), std::int64_t{0}), t.trials);
    // EPSA isolates one sensor for fault 1 and two for faults 2 and 3: Table 3's columns sum
    // to fault1 + 2 (fault2 + fault3), as the paper's own do.
    const std::int64_t isolations =
        std::accumulate(t.isolated_by_sensor.begin(), t.isolated_by_sensor.end(), std::int64_t{0});
    EXPECT_EQ(isolations, t.count(FaultClass::fault1) + 2 * (t.count(FaultClass::fault2) + t.count(FaultClass::fault3)))
        << scenario_label(row.scenario.faulty);
    EXPECT_LE(t.exact_isolated, t.first_isolated);
    EXPECT_LE(t.first_isolated, t.any_isolated);
  }
}

// Modified-EPSA's stage 1 is EPSA: reading EPSA's decision off the Modified-EPSA result
// (as the runner does) must equal running an EPSA engine.
TEST(MonteCarlo, EpsaStageOfModifiedEpsaIsEpsa) {
  const fdi::Geometry cone = fdi::Geometry::cone();
  const fdi::NoiseModel noise = fdi::NoiseModel::uniform(7, 0.01);
  fdi::ExtendedParitySpace epsa(cone, noise, {fdi::Method::epsa, 0.08, 3.0});
  fdi::ExtendedParitySpace modified(cone, noise, {fdi::Method::modified_epsa, 0.08, 3.0});
  const TrialModel model(cone, TrialConditions{});
  EpochPair e;
  fdi::EpochResult a;
  fdi::EpochResult b;
  int differing_final = 0;
  for (int t = 0; t < 1000; ++t) {
    TrialRandom r(4, static_cast<std::uint64_t>(t));
    model.draw(FaultScenario{fdi::SensorSet{0, 1}, 5.0, FaultSigns::same}, r, e);
    const fdi::EpochInput input{std::span<const double>(e.current_mps2.data(), 7), fdi::SensorSet::first(7),
                                std::span<const double>(e.previous_mps2.data(), 7), fdi::SensorSet::first(7)};
    epsa.evaluate(input, a);
    modified.evaluate(input, b);
    ASSERT_EQ(a.fault_class, b.epsa_class) << "trial " << t;
    ASSERT_EQ(a.isolated, b.epsa_isolated) << "trial " << t;
    if (b.isolated != b.epsa_isolated) ++differing_final;
  }
  EXPECT_GT(differing_final, 0) << "the DSD stage never acted: the comparison would be vacuous";
}

// Fixed seed, bounds of at least four standard errors around the values docs/reproduction.md
// reports, so only a real change of behaviour fails them.
TEST(MonteCarloStatistics, SmallAngleDoubleFaultAtFn10IsDetectedAndIsolated) {
  const auto t = MonteCarlo(settings(2)).run(FaultScenario{fdi::SensorSet{0, 3}, 10.0, FaultSigns::same}, 2000, false);
  EXPECT_GE(t.epsa.detected(), 1980);      // >= 99%; paper 100%
  EXPECT_GE(t.epsa.exact_isolated, 1800);  // >= 90%; paper 92.9%, ours 92.5%
}

TEST(MonteCarloStatistics, WideAngleDoubleFaultIsolatesAboutThreeQuartersAtFn10) {
  const auto t = MonteCarlo(settings(2)).run(FaultScenario{fdi::SensorSet{0, 1}, 10.0, FaultSigns::same}, 2000, false);
  EXPECT_GE(t.epsa.exact_isolated, 1400);  // 70%; paper about 76%, SE 1%
  EXPECT_LE(t.epsa.exact_isolated, 1620);  // 81%
}

TEST(MonteCarloStatistics, ModifiedEpsaGainsOnTheWideAngleDoubleFault) {
  const auto t = MonteCarlo(settings(2)).run(kPair12AtFn5, 2000, false);
  // Paper: 22.7% -> 50.5% of all trials; ours 19% -> 47%. A gain below 15 points is a regression.
  EXPECT_GE(t.modified_epsa.first_isolated - t.epsa.first_isolated, 300);
  EXPECT_EQ(t.modified_epsa.detected(), t.epsa.detected()) << "the DSD stage reclassifies, it never detects";
}

// PSA declares a fault exactly when the full-set FD exceeds its chi-square threshold, so in
// fault-free trials its alarm rate is the configured false-alarm probability.
TEST(MonteCarloStatistics, PsaFalseAlarmRateIsTheConfiguredProbability) {
  const auto t = MonteCarlo(settings(2)).run(FaultScenario{}, 20000, true);
  EXPECT_NEAR(static_cast<double>(t.psa.any_isolated) / 20000.0, 0.08, 0.01);  // SE 0.0019
  EXPECT_LT(t.epsa.any_isolated, t.psa.any_isolated);
}

TEST(MonteCarlo, RefusesSettingsItCannotRun) {
  MonteCarloSettings s = settings(1);
  s.conditions.sigma_mps2 = 0.0;
  EXPECT_THROW(MonteCarlo{s}, std::invalid_argument);
  s = settings(1);
  s.conditions.motion_sigma_mps2 = -1.0;
  EXPECT_THROW(MonteCarlo{s}, std::invalid_argument);
  s = settings(0);
  EXPECT_THROW(MonteCarlo{s}, std::invalid_argument);
  s = settings(1);
  s.false_alarm_probability = 1.5;
  EXPECT_THROW(MonteCarlo{s}, fdi::ConfigurationError);
}

TEST(Experiments, PairTableHasThePapersSixPairsAndAngles) {
  const auto rows = run_pair_table(MonteCarlo(settings(1)), 10.0, FaultSigns::same, 10, false);
  ASSERT_EQ(rows.size(), 6U);
  EXPECT_EQ(scenario_label(rows.front().scenario.faulty), "1-2");
  EXPECT_EQ(scenario_label(rows.back().scenario.faulty), "1-7");
  // Table 2's angles: 124.18, 97.97, 78.43, 78.43, 97.97, 124.18 deg.
  const double expected[] = {124.18, 97.97, 78.43, 78.43, 97.97, 124.18};
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_NEAR(rows[i].fault_direction_angle_deg, expected[i], 0.01);
}

}  // namespace
}  // namespace rimu::mc
