#pragma once
// The measurement matrix H of eq. (1): one unit sensitive axis per sensor, in the RIMU body
// frame. Built from the cone of protocol.md or from configured axes, and validated once, so
// everything downstream can assume a usable geometry.

#include <array>
#include <span>

#include <Eigen/Core>

#include "fdi/linear_algebra.hpp"

namespace rimu::fdi {

class Geometry {
 public:
  // protocol.md and the paper's Fig. 1: 54.74 deg from the z axis (the "magic angle", at which
  // the cone's H^T H is isotropic).
  static constexpr double kPaperConeHalfAngleDeg = 54.74;
  static constexpr int kPaperSensorCount = 7;

  // h_k = [sin a cos t_k, sin a sin t_k, cos a], t_k = 2 pi (k-1) / n.
  static Geometry cone(int sensor_count = kPaperSensorCount, double half_angle_deg = kPaperConeHalfAngleDeg);
  // Rows are normalised. Throws ConfigurationError naming the sensor for a zero or
  // non-finite axis, and the rank for axes that do not span three dimensions.
  static Geometry from_axes(std::span<const std::array<double, 3>> axes);

  int sensor_count() const { return static_cast<int>(axes_.rows()); }
  const AxisMatrix& axes() const { return axes_; }
  Eigen::Vector3d axis(int k) const { return axes_.row(k).transpose(); }

 private:
  explicit Geometry(const AxisMatrix& axes) : axes_(axes) {}
  AxisMatrix axes_;
};

}  // namespace rimu::fdi
