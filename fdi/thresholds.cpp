#include "fdi/thresholds.hpp"

#include <cmath>
#include <string>

#include <boost/math/distributions/chi_squared.hpp>

#include "fdi/configuration_error.hpp"

namespace rimu::fdi {

double chi_square_threshold(double false_alarm_probability, int degrees_of_freedom) {
  if (!(false_alarm_probability > 0.0 && false_alarm_probability < 1.0)) {
    throw ConfigurationError(
        Setting::false_alarm_probability,
        "threshold: false-alarm probability " + std::to_string(false_alarm_probability) + " is outside (0, 1)");
  }
  if (degrees_of_freedom < 1) {
    throw ConfigurationError(Setting::sensor_axes, "threshold: a group with " + std::to_string(degrees_of_freedom) +
                                                       " degrees of freedom has no parity space to test");
  }
  const boost::math::chi_squared distribution(degrees_of_freedom);
  return boost::math::quantile(boost::math::complement(distribution, false_alarm_probability));
}

double fd_threshold(double false_alarm_probability, int degrees_of_freedom, double sigma_mps2) {
  if (!std::isfinite(sigma_mps2) || sigma_mps2 <= 0.0) {
    throw ConfigurationError(Setting::sensor_sigmas,
                             "threshold: sigma " + std::to_string(sigma_mps2) + " m/s^2 must be finite and positive");
  }
  return chi_square_threshold(false_alarm_probability, degrees_of_freedom) * sigma_mps2 * sigma_mps2;
}

}  // namespace rimu::fdi
