#include "fdi/geometry.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/SVD>

#include "fdi/configuration_error.hpp"

namespace rimu::fdi {
namespace {

void require_sensor_count(int n) {
  if (n < kMinSensors || n > kMaxSensors) {
    throw ConfigurationError(Setting::sensor_axes,
                             "geometry: " + std::to_string(n) + " sensors; parity-space FDI needs " +
                                 std::to_string(kMinSensors) + " to " + std::to_string(kMaxSensors));
  }
}

// Singular values below this fraction of the largest mean the axes span fewer than three
// dimensions for any practical purpose (the specific force would be unobservable).
constexpr double kRankTolerance = 1e-9;

}  // namespace

Geometry Geometry::cone(int sensor_count, double half_angle_deg) {
  require_sensor_count(sensor_count);
  if (!std::isfinite(half_angle_deg) || half_angle_deg <= 0.0 || half_angle_deg >= 180.0) {
    throw ConfigurationError(Setting::sensor_axes, "geometry: cone half-angle " + std::to_string(half_angle_deg) +
                                                       " deg is outside (0, 180)");
  }
  const double a = half_angle_deg * std::numbers::pi / 180.0;
  std::array<std::array<double, 3>, kMaxSensors> axes{};
  for (int k = 0; k < sensor_count; ++k) {
    const double t = 2.0 * std::numbers::pi * k / sensor_count;
    axes[static_cast<std::size_t>(k)] = {std::sin(a) * std::cos(t), std::sin(a) * std::sin(t), std::cos(a)};
  }
  return from_axes(std::span(axes.data(), static_cast<std::size_t>(sensor_count)));
}

Geometry Geometry::from_axes(std::span<const std::array<double, 3>> axes) {
  const int n = static_cast<int>(axes.size());
  require_sensor_count(n);
  AxisMatrix h(n, 3);
  for (int k = 0; k < n; ++k) {
    const auto& a = axes[static_cast<std::size_t>(k)];
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(a[static_cast<std::size_t>(c)])) {
        throw ConfigurationError(Setting::sensor_axes, "geometry: axis of sensor " + std::to_string(k + 1) +
                                                           " has a non-finite component " + std::to_string(c));
      }
      h(k, c) = a[static_cast<std::size_t>(c)];
    }
    const double norm = h.row(k).norm();
    if (!(norm > 0.0)) {
      throw ConfigurationError(Setting::sensor_axes,
                               "geometry: axis of sensor " + std::to_string(k + 1) + " is the zero vector");
    }
    h.row(k) /= norm;
  }
  const Eigen::MatrixXd dense = h;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
  const Eigen::Vector3d s = svd.singularValues();
  const int rank = static_cast<int>((s.array() > kRankTolerance * s(0)).count());
  if (rank < 3) {
    throw ConfigurationError(Setting::sensor_axes, "geometry: the " + std::to_string(n) +
                                                       " axes are rank-deficient (rank " + std::to_string(rank) +
                                                       " of 3): the specific force is not observable");
  }
  return Geometry(h);
}

}  // namespace rimu::fdi
