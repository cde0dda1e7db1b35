#include "fdi/noise_model.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "fdi/configuration_error.hpp"

namespace rimu::fdi {

NoiseModel NoiseModel::uniform(int sensor_count, double sigma_mps2) {
  if (sensor_count < 1 || sensor_count > kMaxSensors) {
    throw ConfigurationError(Setting::sensor_sigmas, "noise model: " + std::to_string(sensor_count) +
                                                         " sensors (at most " + std::to_string(kMaxSensors) + ")");
  }
  const std::vector<double> sigmas(static_cast<std::size_t>(sensor_count), sigma_mps2);
  return NoiseModel(sigmas);
}

NoiseModel::NoiseModel(std::span<const double> sigma_mps2) : count_(static_cast<int>(sigma_mps2.size())) {
  if (count_ < 1 || count_ > kMaxSensors) {
    throw ConfigurationError(Setting::sensor_sigmas, "noise model: " + std::to_string(count_) + " sigmas (1 to " +
                                                         std::to_string(kMaxSensors) + " expected)");
  }
  double sum_sq = 0.0;
  for (int k = 0; k < count_; ++k) {
    const double s = sigma_mps2[static_cast<std::size_t>(k)];
    if (!std::isfinite(s) || s <= 0.0) {
      throw ConfigurationError(Setting::sensor_sigmas, "noise model: sigma of sensor " + std::to_string(k + 1) +
                                                           " is " + std::to_string(s) +
                                                           " m/s^2; it must be finite and positive");
    }
    sigma_[static_cast<std::size_t>(k)] = s;
    sum_sq += s * s;
  }
  reference_ = std::sqrt(sum_sq / count_);
  for (int k = 0; k < count_; ++k)
    whitening_[static_cast<std::size_t>(k)] = reference_ / sigma_[static_cast<std::size_t>(k)];
}

}  // namespace rimu::fdi
