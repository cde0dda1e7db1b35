#pragma once
// One Monte Carlo trial of section IV: two consecutive epochs of the seven accelerometers,
// t-1 healthy and t with the faults applied at onset, white noise on every sensor at both.
// The paper leaves the vehicle's motion between the epochs unsaid; it is a parameter here
// because the DSD of Modified-EPSA (eq. 6) sees it and EPSA does not.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "fdi/geometry.hpp"
#include "fdi/sensor_set.hpp"
#include "tools/mc/trial_random.hpp"

namespace rimu::mc {

enum class FaultSigns : std::uint8_t {
  same,      // every faulty sensor reads high by F/N sigma
  opposite,  // the first faulty sensor high, the others low
  random,    // each faulty sensor's sign a fair coin, per trial
};

std::string_view to_string(FaultSigns signs);
bool parse_fault_signs(std::string_view text, FaultSigns& out);

// Which sensors fail and how hard. An empty set is the fault-free trial.
struct FaultScenario {
  fdi::SensorSet faulty;
  double fault_to_noise = 0.0;  // F/N: fault magnitude in units of the sensor sigma
  FaultSigns signs = FaultSigns::same;
  // The sensor whose isolation the figures' "sensor 1" curves count; -1 = lowest faulty.
  int first_sensor() const { return faulty.lowest(); }
};

// "1-2" for {0, 1}, "1" for {0}, "none" for the empty set: 1-based, as the paper writes them.
std::string scenario_label(fdi::SensorSet faulty);

struct TrialConditions {
  static constexpr double kStandardGravityMps2 = 9.80665;

  double sigma_mps2 = 0.01;  // white noise of every sensor, each epoch
  // Specific force at t-1: a level vehicle at rest feels +1 g along the body z axis.
  Eigen::Vector3d specific_force_mps2{0.0, 0.0, kStandardGravityMps2};
  // Standard deviation, per body axis, of the specific-force change from t-1 to t.
  double motion_sigma_mps2 = 0.0;
  // Eq. (1)'s misalignment M: each sensor's true axis is tilted from its nominal one (which
  // the FDI keeps using) by a small angle with this sigma per perpendicular direction, mrad.
  // One fixed realisation per misalignment_seed: a particular IMU, the same in every trial.
  double misalignment_mrad = 0.0;
  std::uint64_t misalignment_seed = 1;
};

struct EpochPair {
  std::array<double, fdi::kMaxSensors> previous_mps2{};
  std::array<double, fdi::kMaxSensors> current_mps2{};
};

class TrialModel {
 public:
  TrialModel(const fdi::Geometry& geometry, const TrialConditions& conditions);

  int sensor_count() const { return n_; }
  const TrialConditions& conditions() const { return conditions_; }
  // The axes the sensors really measure along (the nominal ones unless misaligned).
  const Eigen::Vector3d& true_axis(int k) const { return axes_[static_cast<std::size_t>(k)]; }

  // Draws one trial's epochs. The draw order is fixed (noise at t-1, noise at t, motion,
  // signs) so a given generator state always gives the same trial.
  void draw(const FaultScenario& scenario, TrialRandom& random, EpochPair& out) const;

 private:
  int n_ = 0;
  TrialConditions conditions_;
  std::array<Eigen::Vector3d, fdi::kMaxSensors> axes_{};
};

}  // namespace rimu::mc
