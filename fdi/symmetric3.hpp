#pragma once
// A symmetric 3x3 matrix stored as its six distinct entries: the inverse Gram matrices of the
// EPSA groups, of which a 7-sensor table holds 29 and a 16-sensor table 137.

#include <Eigen/Core>

namespace rimu::fdi {

struct Symmetric3 {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;

  double quadratic(const Eigen::Vector3d& b) const {
    return xx * b.x() * b.x() + yy * b.y() * b.y() + zz * b.z() * b.z() +
           2.0 * (xy * b.x() * b.y() + xz * b.x() * b.z() + yz * b.y() * b.z());
  }
  Eigen::Vector3d times(const Eigen::Vector3d& b) const {
    return {xx * b.x() + xy * b.y() + xz * b.z(), xy * b.x() + yy * b.y() + yz * b.z(),
            xz * b.x() + yz * b.y() + zz * b.z()};
  }
  Eigen::Matrix3d matrix() const {
    Eigen::Matrix3d m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

// Inverse by the adjugate. False when the matrix is numerically singular relative to its own
// scale (the group's axes do not span three dimensions).
inline bool invert_symmetric(const Eigen::Matrix3d& a, Symmetric3& inverse) {
  const double c00 = a(1, 1) * a(2, 2) - a(1, 2) * a(1, 2);
  const double c01 = a(0, 2) * a(1, 2) - a(0, 1) * a(2, 2);
  const double c02 = a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1);
  const double det = a(0, 0) * c00 + a(0, 1) * c01 + a(0, 2) * c02;
  const double scale = a.trace();
  if (!(det > 1e-12 * scale * scale * scale)) return false;
  const double inv = 1.0 / det;
  inverse.xx = c00 * inv;
  inverse.xy = c01 * inv;
  inverse.xz = c02 * inv;
  inverse.yy = (a(0, 0) * a(2, 2) - a(0, 2) * a(0, 2)) * inv;
  inverse.yz = (a(0, 2) * a(0, 1) - a(0, 0) * a(1, 2)) * inv;
  inverse.zz = (a(0, 0) * a(1, 1) - a(0, 1) * a(0, 1)) * inv;
  return true;
}

}  // namespace rimu::fdi
