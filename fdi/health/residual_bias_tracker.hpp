#pragma once
// Sensor biases that wander (bias instability, temperature) are not faults, yet a detector that
// accumulates evidence over tens of epochs sees a steady bias of a fraction of sigma as one: a
// healthy hour of MEMS bias walk (2e-4 m/s^2/sqrt(s)) ends in false isolations without this.
// The tracker follows the part of each sensor's bias that parity can see (its least-squares
// residual; the rest is indistinguishable from specific force) with a time constant of
// thousands of epochs, far longer than any detection window (64), so a fault is detected long
// before it could be absorbed; the engine subtracts the estimate before FDI. The estimates stay
// in the residual space (clamping one would let the others explain its excess as specific
// force): a walk past the configured budget is for the engine to judge (HealthReason::bias_drift,
// beyond_budget).
// The time constant is in epochs, not seconds, because the detection windows are: the walk
// left in the residual is then smaller at higher rates, which have more epochs to false-alarm in.
// Pure: no time, no I/O, no allocation.

#include <array>
#include <cmath>
#include <span>

#include <Eigen/Core>

#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

class ResidualBiasTracker {
 public:
  // time_constant_epochs 0 disables tracking (the paper's memoryless parity); otherwise
  // positive (ConfigurationError).
  ResidualBiasTracker(int sensor_count, int time_constant_epochs);

  bool enabled() const { return time_constant_epochs_ > 0; }
  double estimate_mps2(int sensor) const { return estimate_mps2_[static_cast<std::size_t>(sensor)]; }

  // Least-squares residuals (m/s^2) of the corrected values of `sensors` in an epoch judged
  // healthy: each estimate moves 1/time-constant of the way toward zero mean residual.
  void learn(SensorSet sensors, std::span<const double> residual_mps2);
  // Takes out what a bias of `bias_mps2` on `sensor` alone contributes: `column` is that
  // sensor's column of the residual projector of the sensors in use (its residual pattern).
  void remove(std::span<const double> column, SensorSet sensors, double bias_mps2);

  // The estimates are the biases' visible part only: the biases themselves are every
  // b = estimate + H x (x any specific-force-like offset, which parity cannot see). A sensor is
  // beyond a per-sensor budget of `limit_mps2` only where no such b keeps every sensor in
  // `sensors` within it, and it is that sensor (not a neighbour whose estimate carries its trace)
  // where freeing it alone, and no other, lets every other one be within. Returns the sensor;
  // kWithinBudget where some b keeps them all within (a walk within the budget is never a fault);
  // kAmbiguous where more than one could be the one (wait: the walk that goes on tells them
  // apart); kSeveral where freeing any one is not enough (two or more are beyond in every b).
  // `axes` are the sensors' unit axes.
  // Whether some visible estimate of `sensors` is past the budget; where none is, x = 0 keeps
  // them all within and beyond_budget needs no search (every healthy epoch: inline for that).
  bool any_past(SensorSet sensors, double limit_mps2) const {
    for (int k : sensors)
      if (std::abs(estimate_mps2_[static_cast<std::size_t>(k)]) > limit_mps2) return true;
    return false;
  }
  static constexpr int kWithinBudget = -1;
  static constexpr int kAmbiguous = -2;
  static constexpr int kSeveral = -3;
  int beyond_budget(SensorSet sensors, const std::array<Eigen::Vector3d, kMaxSensors>& axes, double limit_mps2) const;

 private:
  int sensor_count_;
  int time_constant_epochs_;
  std::array<double, kMaxSensors> estimate_mps2_{};
};

}  // namespace rimu::fdi
