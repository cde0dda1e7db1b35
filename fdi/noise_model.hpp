#pragma once
// Per-sensor white-noise sigma and the whitening it implies. Measurements are scaled by
// sigma_ref / sigma_k, so with equal sigmas nothing changes and FD keeps the paper's physical
// units ((m/s^2)^2), while unequal sigmas still give chi-square statistics.

#include <array>
#include <span>

#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

class NoiseModel {
 public:
  static NoiseModel uniform(int sensor_count, double sigma_mps2);
  // Throws ConfigurationError naming the sensor whose sigma is not finite and positive.
  explicit NoiseModel(std::span<const double> sigma_mps2);

  int sensor_count() const { return count_; }
  double sigma_mps2(int k) const { return sigma_[static_cast<std::size_t>(k)]; }
  // RMS of the sigmas: the scale FD thresholds are expressed in.
  double reference_sigma_mps2() const { return reference_; }
  // sigma_ref / sigma_k.
  double whitening(int k) const { return whitening_[static_cast<std::size_t>(k)]; }

 private:
  int count_ = 0;
  double reference_ = 0.0;
  std::array<double, kMaxSensors> sigma_{};
  std::array<double, kMaxSensors> whitening_{};
};

}  // namespace rimu::fdi
