#include "fdi/health/residual_bias_tracker.hpp"

#include <cmath>
#include <string>

#include "fdi/configuration_error.hpp"

namespace rimu::fdi {

ResidualBiasTracker::ResidualBiasTracker(int sensor_count, int time_constant_epochs)
    : sensor_count_(sensor_count), time_constant_epochs_(time_constant_epochs) {
  if (time_constant_epochs < 0) {
    throw ConfigurationError(Setting::bias_time_constant_epochs, "health engine: bias time constant " +
                                                                     std::to_string(time_constant_epochs) +
                                                                     " epochs must be 0 (off) or positive");
  }
}

void ResidualBiasTracker::learn(SensorSet sensors, std::span<const double> residual_mps2) {
  if (!enabled()) return;
  const double gain = 1.0 / time_constant_epochs_;
  for (int k : sensors) {
    const auto i = static_cast<std::size_t>(k);
    if (k >= sensor_count_ || !std::isfinite(residual_mps2[i])) continue;
    estimate_mps2_[i] += gain * residual_mps2[i];
  }
}

void ResidualBiasTracker::remove(std::span<const double> column, SensorSet sensors, double bias_mps2) {
  for (int k : sensors) {
    if (k < sensor_count_)
      estimate_mps2_[static_cast<std::size_t>(k)] -= bias_mps2 * column[static_cast<std::size_t>(k)];
  }
}

}  // namespace rimu::fdi
