#pragma once
// The health engine tests' rig, shared by the engine's and the bias tracking's tests.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "fdi/health/health_engine.hpp"

namespace rimu::fdi {

constexpr double kSigma = 0.01;
constexpr std::int64_t kPeriodNs = 10'000'000;  // 100 Hz

// Drives an engine with noisy cone measurements; faults and reading states are set per test.
class Rig {
 public:
  explicit Rig(HealthEngineSettings settings = {}, std::uint64_t seed = 1, std::int64_t period_ns = kPeriodNs)
      : geometry_(Geometry::cone()),
        engine_(geometry_, NoiseModel::uniform(7, kSigma), settings),
        rng_(seed),
        readings_(7),
        period_ns_(period_ns) {}

  const HealthStatus& step() {
    ++epoch_;
    const double t_s = static_cast<double>(epoch_) * static_cast<double>(period_ns_) * 1e-9;
    const Eigen::Vector3d x(0.3 * std::sin(2.0 * t_s), 0.1, 9.81);
    for (int k = 0; k < 7; ++k) {
      auto& r = readings_[static_cast<std::size_t>(k)];
      if (frozen_[static_cast<std::size_t>(k)]) continue;
      r.value_mps2 = geometry_.axis(k).dot(x) + kSigma * normal_(rng_) + bias[static_cast<std::size_t>(k)];
    }
    return engine_.update(time_ns(), readings_);
  }
  const HealthStatus& run(int epochs) {
    for (int e = 1; e < epochs; ++e) step();
    return step();
  }
  std::int64_t time_ns() const { return static_cast<std::int64_t>(epoch_) * period_ns_ + 1'700'000'000'000'000'000; }
  SensorReading& reading(int k) { return readings_[static_cast<std::size_t>(k)]; }
  void freeze(int k) { frozen_[static_cast<std::size_t>(k)] = true; }
  HealthEngine& engine() { return engine_; }
  const Geometry& geometry() const { return geometry_; }
  const SensorHealth& sensor(int k) const { return engine_.status().sensors[static_cast<std::size_t>(k)]; }

  std::array<double, 7> bias{};

 private:
  Geometry geometry_;
  HealthEngine engine_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::vector<SensorReading> readings_;
  std::array<bool, 7> frozen_{};
  std::int64_t period_ns_;
  std::uint64_t epoch_ = 0;
};

inline SensorSet faulty_set(const HealthStatus& s) {
  SensorSet f;
  for (int k = 0; k < s.sensor_count; ++k) {
    if (s.sensors[static_cast<std::size_t>(k)].state == SensorState::faulty) f = f.with(k);
  }
  return f;
}

}  // namespace rimu::fdi
