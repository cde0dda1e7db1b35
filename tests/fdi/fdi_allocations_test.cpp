// "No allocation per epoch after construction" (fdi/'s contract, extended_parity_space.hpp and
// health_engine.hpp): counted, with the global operator new replaced in this test binary only.
// Each run goes through what makes the paths branch: every method and detector, sensors
// dropping out and back (new availability tables), faults latched, stale, invalid, missing and
// non-finite readings, a flat line, bias tracking and online noise estimation, resets.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "fdi/extended_parity_space.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/health/sequential_detector.hpp"
#include "tests/allocation_counter.hpp"

namespace rimu::fdi {
namespace {

constexpr double kSigma = 0.01;
constexpr int kSensors = 7;
constexpr int kEpochs = 6000;
constexpr std::int64_t kPeriodNs = 10'000'000;

// Cone measurements of a moving vehicle with a scripted life: which sensors are available, the
// faults on them, and what the readings say. Built (and its storage sized) before counting.
class Script {
 public:
  Script() : geometry_(Geometry::cone(kSensors)), values_(kSensors), readings_(kSensors) {}

  const Geometry& geometry() const { return geometry_; }

  // Epoch e's values (with faults) into values(); the availability the core is asked about.
  SensorSet measure(int e) {
    const double t_s = 0.01 * e;
    const Eigen::Vector3d f(0.4 * std::sin(1.1 * t_s), 0.2 * std::cos(0.5 * t_s), 9.81);
    for (int k = 0; k < kSensors; ++k) {
      const auto i = static_cast<std::size_t>(k);
      values_[i] = geometry_.axis(k).dot(f) + kSigma * normal_(rng_);
    }
    if (e >= 1000) values_[2] += 0.08;                            // a step, latched
    if (e >= 2000 && e < 2400) values_[5] += 0.002 * (e - 2000);  // a ramp
    if (e >= 3000 && e < 3200) {                                  // a double fault
      values_[0] += 0.1;
      values_[3] -= 0.1;
    }
    if (e == 3500) values_[6] = std::nan("");
    SensorSet available = SensorSet::first(kSensors);
    if (e % 500 >= 400) available = available.without(e % 7);  // one out, a different one each time
    if (e >= 4000 && e < 4100) available = SensorSet{0, 1, 2, 3};
    if (e >= 4100 && e < 4150) available = SensorSet{0, 1, 2};
    return available;
  }

  // The same epoch as the health engine's readings: out-of-set sensors stale, missing or
  // invalid in turn, and a sensor stuck on one value for a while.
  const std::vector<SensorReading>& readings(int e) {
    const SensorSet available = measure(e);
    for (int k = 0; k < kSensors; ++k) {
      const auto i = static_cast<std::size_t>(k);
      SensorReading& r = readings_[i];
      r = SensorReading{values_[i], 0.0, ReadingStatus::fresh, 0};
      if (!available.contains(k)) {
        switch (e % 3) {
          case 0: r.status = ReadingStatus::stale; break;
          case 1: r.status = ReadingStatus::missing; break;
          default:
            r.status = ReadingStatus::invalid;
            r.flags = kReadingSaturated;
            break;
        }
      }
    }
    if (e >= 5000 && e < 5100) readings_[4].value_mps2 = 1.25;  // flat line
    return readings_;
  }

  std::span<const double> values() const { return values_; }

 private:
  Geometry geometry_;
  std::mt19937_64 rng_{5};
  std::normal_distribution<double> normal_;
  std::vector<double> values_;
  std::vector<SensorReading> readings_;
};

TEST(FdiAllocations, TheCounterCounts) {
  const std::size_t before = test::allocation_count();
  std::vector<int> v(10);
  EXPECT_EQ(test::allocation_count(), before + 1);
}

TEST(FdiAllocations, EpsaEvaluationAllocatesNothing) {
  const NoiseModel noise = NoiseModel::uniform(kSensors, kSigma);
  for (const Method method : {Method::psa, Method::epsa, Method::modified_epsa}) {
    for (const DsdSignal dsd : {DsdSignal::raw, DsdSignal::motion_compensated}) {
      Script script;
      EpsaSettings settings;
      settings.method = method;
      settings.dsd_signal = dsd;
      ExtendedParitySpace core(script.geometry(), noise, settings);
      std::vector<double> previous(kSensors);
      SensorSet previous_available;
      EpochResult result;
      int isolating = 0;
      const std::size_t before = test::allocation_count();
      for (int e = 0; e < kEpochs; ++e) {
        const SensorSet available = script.measure(e);
        core.evaluate(
            EpochInput{script.values(), available, e == 0 ? std::span<const double>{} : previous, previous_available},
            result);
        isolating += !result.isolated.empty();
        std::copy(script.values().begin(), script.values().end(), previous.begin());
        previous_available = available;
      }
      EXPECT_EQ(test::allocation_count() - before, 0U) << to_string(method) << " dsd " << static_cast<int>(dsd);
      if (method != Method::psa) {
        EXPECT_GT(isolating, 0) << "the faulty paths ran";
      }
      EXPECT_GT(core.table_builds(), 1);
    }
  }
}

TEST(FdiAllocations, TheSequentialDetectorAllocatesNothing) {
  Script script;
  const NoiseModel noise = NoiseModel::uniform(kSensors, kSigma);
  ExtendedParitySpace core(script.geometry(), noise, EpsaSettings{Method::epsa});
  SequentialDetector detector(script.geometry(), noise, SequentialSettings{});
  EpochResult result;
  int isolating = 0;
  const std::size_t before = test::allocation_count();
  for (int e = 0; e < kEpochs; ++e) {
    const SensorSet available = script.measure(e);
    core.evaluate(EpochInput{script.values(), available}, result);
    const SequentialDecision& d = detector.update(result.available, core.whitened_residuals(), e >= 2500 ? 1.5 : 1.0);
    isolating += !d.isolate.empty();
    if (e % 1000 == 999) detector.restart();
  }
  EXPECT_EQ(test::allocation_count() - before, 0U);
  EXPECT_GT(isolating, 0) << "the isolating paths ran";
}

TEST(FdiAllocations, HealthEngineUpdateAllocatesNothingWithEitherDetector) {
  const NoiseModel noise = NoiseModel::uniform(kSensors, kSigma);
  for (const DetectorKind detector : {DetectorKind::sequential, DetectorKind::epsa, DetectorKind::modified_epsa}) {
    for (const bool online_noise : {false, true}) {
      Script script;
      HealthEngineSettings settings;
      settings.detector = detector;
      settings.estimate_noise_online = online_noise;
      settings.flat_line_epochs = 20;
      settings.bias_time_constant_epochs = online_noise ? 0 : 500;
      HealthEngine engine(script.geometry(), noise, settings);
      std::uint64_t latched_epochs = 0;
      const std::size_t before = test::allocation_count();
      for (int e = 0; e < kEpochs; ++e) {
        if (e == 2600 || e == 5500) engine.reset_all(e * kPeriodNs);
        if (e == 3600) (void)engine.reset(2, e * kPeriodNs);
        const HealthStatus& st = engine.update(e * kPeriodNs, script.readings(e));
        for (int k = 0; k < kSensors; ++k)
          latched_epochs += st.sensors[static_cast<std::size_t>(k)].state == SensorState::faulty;
      }
      const std::size_t during = test::allocation_count() - before;
      EXPECT_EQ(during, 0U) << static_cast<int>(detector) << " online noise " << online_noise;
      const HealthStatus& st = engine.status();
      EXPECT_GT(st.isolations_total, 1U) << "faults were latched";
      EXPECT_GT(latched_epochs, 1000U);
      EXPECT_GT(st.sensors[0].epochs_stale + st.sensors[1].epochs_stale, 0U);
      EXPECT_GT(st.sensors[0].epochs_invalid + st.sensors[1].epochs_invalid, 0U);
    }
  }
}

}  // namespace
}  // namespace rimu::fdi
