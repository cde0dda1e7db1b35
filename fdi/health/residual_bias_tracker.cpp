#include "fdi/health/residual_bias_tracker.hpp"

#include <cmath>
#include <string>

#include <Eigen/LU>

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

namespace {

// Whether some offset x keeps |estimate_j + h_j . x| <= limit for every j in `sensors`: a
// bounded polytope in x (the axes span 3-D), so non-empty exactly when one of its vertices is
// feasible, and each vertex has three active bounds of three sensors with independent axes.
// Without three such axes nothing bounds x, and the sensors are taken as within.
bool explained_within(SensorSet sensors, const std::array<double, kMaxSensors>& estimate,
                      const std::array<Eigen::Vector3d, kMaxSensors>& axes, double limit) {
  const double tolerance = 1e-9 * limit;
  bool spans = false;
  for (int a : sensors) {
    for (int b : sensors) {
      if (b <= a) continue;
      for (int c : sensors) {
        if (c <= b) continue;
        Eigen::Matrix3d h;
        h << axes[static_cast<std::size_t>(a)].transpose(), axes[static_cast<std::size_t>(b)].transpose(),
            axes[static_cast<std::size_t>(c)].transpose();
        // Fixed-size 3 x 3: the determinant and the inverse by cofactors, not a pivoted LU (which
        // was most of the search's time, and the search runs on every epoch some estimate is past).
        if (!(std::abs(h.determinant()) > 1e-6)) continue;
        spans = true;
        const Eigen::Matrix3d inverse = h.inverse();
        const Eigen::Vector3d offset(estimate[static_cast<std::size_t>(a)], estimate[static_cast<std::size_t>(b)],
                                     estimate[static_cast<std::size_t>(c)]);
        for (int signs = 0; signs < 8; ++signs) {
          const Eigen::Vector3d bound((signs & 1) ? limit : -limit, (signs & 2) ? limit : -limit,
                                      (signs & 4) ? limit : -limit);
          const Eigen::Vector3d x = inverse * (bound - offset);
          bool inside = true;
          for (int k : sensors) {
            const auto i = static_cast<std::size_t>(k);
            if (!(std::abs(estimate[i] + axes[i].dot(x)) <= limit + tolerance)) {
              inside = false;
              break;
            }
          }
          if (inside) return true;
        }
      }
    }
  }
  return !spans;
}

}  // namespace

int ResidualBiasTracker::beyond_budget(SensorSet sensors, const std::array<Eigen::Vector3d, kMaxSensors>& axes,
                                       double limit_mps2) const {
  if (!any_past(sensors, limit_mps2) || explained_within(sensors, estimate_mps2_, axes, limit_mps2))
    return kWithinBudget;
  int found = kSeveral;
  for (int k : sensors) {
    if (!explained_within(sensors.without(k), estimate_mps2_, axes, limit_mps2)) continue;
    if (found >= 0) return kAmbiguous;
    found = k;
  }
  return found;
}

}  // namespace rimu::fdi
