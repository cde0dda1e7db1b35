#include "tools/mc/trial_model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>
#include <gtest/gtest.h>

namespace rimu::mc {
namespace {

const fdi::Geometry kCone = fdi::Geometry::cone();

TEST(TrialModel, HealthyEpochsAreTheProjectedForcePlusNoiseOfTheGivenSigma) {
  TrialConditions c;
  c.sigma_mps2 = 0.02;
  const TrialModel model(kCone, c);
  double sum_sq = 0.0;
  int count = 0;
  EpochPair e;
  for (int t = 0; t < 2000; ++t) {
    TrialRandom r(3, static_cast<std::uint64_t>(t));
    model.draw(FaultScenario{}, r, e);
    for (int k = 0; k < 7; ++k) {
      const double expected = kCone.axis(k).dot(c.specific_force_mps2);
      for (double m : {e.previous_mps2[static_cast<std::size_t>(k)], e.current_mps2[static_cast<std::size_t>(k)]}) {
        sum_sq += (m - expected) * (m - expected);
        ++count;
      }
    }
  }
  // 28,000 squared residuals: the sample sigma is within 2% of the true one with margin.
  EXPECT_NEAR(std::sqrt(sum_sq / count), 0.02, 0.0004);
}

TEST(TrialModel, FaultsAreAppliedAtOnsetOnlyWithTheirSigns) {
  TrialConditions c;
  c.sigma_mps2 = 0.01;
  const TrialModel model(kCone, c);
  const FaultScenario healthy{};
  for (FaultSigns signs : {FaultSigns::same, FaultSigns::opposite}) {
    const FaultScenario faulty{fdi::SensorSet{0, 3}, 10.0, signs};
    EpochPair a;
    EpochPair b;
    TrialRandom ra(11, 5);
    TrialRandom rb(11, 5);
    model.draw(healthy, ra, a);
    model.draw(faulty, rb, b);
    for (std::size_t k = 0; k < 7; ++k) {
      EXPECT_DOUBLE_EQ(a.previous_mps2[k], b.previous_mps2[k]) << "sensor " << k + 1;
      double fault = 0.0;
      if (k == 0) fault = 0.1;
      if (k == 3) fault = signs == FaultSigns::same ? 0.1 : -0.1;
      EXPECT_NEAR(b.current_mps2[k] - a.current_mps2[k], fault, 1e-12) << "sensor " << k + 1;
    }
  }
}

TEST(TrialModel, RandomSignsTakeBothSigns) {
  const TrialModel model(kCone, TrialConditions{});
  const FaultScenario faulty{fdi::SensorSet{0, 1}, 10.0, FaultSigns::random};
  int negative = 0;
  for (int t = 0; t < 400; ++t) {
    EpochPair healthy;
    EpochPair e;
    TrialRandom r1(2, static_cast<std::uint64_t>(t));
    TrialRandom r2(2, static_cast<std::uint64_t>(t));
    model.draw(FaultScenario{}, r1, healthy);
    model.draw(faulty, r2, e);
    if (e.current_mps2[1] < healthy.current_mps2[1]) ++negative;
  }
  EXPECT_GT(negative, 150);
  EXPECT_LT(negative, 250);
}

// Motion changes the specific force at t and nothing else: the noise of trial i is the same,
// so EPSA, which cannot see the force, decides a trial identically with or without motion.
TEST(TrialModel, MotionMovesOnlyTheForceAtT) {
  TrialConditions still;
  TrialConditions moving = still;
  moving.motion_sigma_mps2 = 0.5;
  const TrialModel a(kCone, still);
  const TrialModel b(kCone, moving);
  EpochPair ea;
  EpochPair eb;
  TrialRandom ra(8, 1);
  TrialRandom rb(8, 1);
  a.draw(FaultScenario{}, ra, ea);
  b.draw(FaultScenario{}, rb, eb);
  Eigen::Matrix<double, 7, 3> h;
  Eigen::Matrix<double, 7, 1> difference;
  for (int k = 0; k < 7; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_DOUBLE_EQ(ea.previous_mps2[i], eb.previous_mps2[i]);
    h.row(k) = kCone.axis(k).transpose();
    difference(k) = eb.current_mps2[i] - ea.current_mps2[i];
  }
  // The difference is H dx exactly: its least-squares residual is zero.
  const Eigen::Vector3d dx = h.colPivHouseholderQr().solve(difference);
  EXPECT_LT((h * dx - difference).norm(), 1e-12);
  EXPECT_GT(dx.norm(), 0.01);
}

TEST(ScenarioLabel, IsOneBasedAsThePaperWritesIt) {
  EXPECT_EQ(scenario_label(fdi::SensorSet{0, 1}), "1-2");
  EXPECT_EQ(scenario_label(fdi::SensorSet{0, 6}), "1-7");
  EXPECT_EQ(scenario_label(fdi::SensorSet{0}), "1");
  EXPECT_EQ(scenario_label(fdi::SensorSet{}), "none");
}

TEST(FaultSigns, ParseAcceptsOnlyTheThreeNames) {
  FaultSigns s{};
  EXPECT_TRUE(parse_fault_signs("opposite", s));
  EXPECT_EQ(s, FaultSigns::opposite);
  EXPECT_FALSE(parse_fault_signs("Same", s));
  EXPECT_FALSE(parse_fault_signs("", s));
}

}  // namespace
}  // namespace rimu::mc

namespace rimu::mc {
namespace {

TEST(TrialModelMisalignment, TiltsEachAxisByAboutTheGivenAngleAndStaysUnit) {
  TrialConditions c;
  c.misalignment_mrad = 2.0;
  const TrialModel model(kCone, c);
  double sum_sq_rad = 0.0;
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(model.true_axis(k).norm(), 1.0, 1e-12);
    const double angle = std::acos(std::min(1.0, model.true_axis(k).dot(kCone.axis(k))));
    EXPECT_GT(angle, 0.0);
    EXPECT_LT(angle, 5 * 2.83e-3);  // Rayleigh with sigma 2 mrad: mean 2.5 mrad
    sum_sq_rad += angle * angle;
  }
  EXPECT_GT(std::sqrt(sum_sq_rad / 7), 0.5e-3);
}

TEST(TrialModelMisalignment, IsOneFixedImuPerSeedAndNoneByDefault) {
  TrialConditions c;
  c.misalignment_mrad = 1.0;
  const TrialModel a(kCone, c);
  const TrialModel b(kCone, c);
  c.misalignment_seed = 2;
  const TrialModel other(kCone, c);
  const TrialModel aligned(kCone, TrialConditions{});
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(a.true_axis(k), b.true_axis(k));
    EXPECT_NE(a.true_axis(k), other.true_axis(k));
    EXPECT_EQ(aligned.true_axis(k), kCone.axis(k));
  }
  // The healthy measurement follows the tilted axis, so it differs from the nominal model's
  // by the bias (h~ - h) . x, the same at both epochs of a static trial.
  EpochPair e_tilted;
  EpochPair e_aligned;
  TrialRandom r1(3, 0);
  TrialRandom r2(3, 0);
  a.draw(FaultScenario{}, r1, e_tilted);
  aligned.draw(FaultScenario{}, r2, e_aligned);
  for (int k = 0; k < 7; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double bias = (a.true_axis(k) - kCone.axis(k)).dot(TrialConditions{}.specific_force_mps2);
    EXPECT_NEAR(e_tilted.previous_mps2[i] - e_aligned.previous_mps2[i], bias, 1e-12);
    EXPECT_NEAR(e_tilted.current_mps2[i] - e_aligned.current_mps2[i], bias, 1e-12);
  }
}

}  // namespace
}  // namespace rimu::mc
