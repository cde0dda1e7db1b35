#include "fdi/parity_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/LU>

#include "fdi/configuration_error.hpp"

namespace rimu::fdi {
namespace {

// A Cholesky pivot of W below this means the leading sensors' parity is degenerate.
constexpr double kPivotTolerance = 1e-10;

}  // namespace

ParityMatrix::ParityMatrix(const AxisMatrix& h) {
  const int n = static_cast<int>(h.rows());
  if (n < kMinSensors || n > kMaxSensors) {
    throw ConfigurationError("parity matrix: " + std::to_string(n) + " sensors (need " +
                             std::to_string(kMinSensors) + " to " + std::to_string(kMaxSensors) + ")");
  }
  const Eigen::Matrix3d gram = h.transpose() * h;
  Eigen::Matrix3d gram_inverse;
  bool invertible = false;
  double determinant = 0.0;
  gram.computeInverseAndDetWithCheck(gram_inverse, determinant, invertible, 1e-12 * std::pow(gram.trace(), 3));
  if (!invertible) {
    throw ConfigurationError("parity matrix: the " + std::to_string(n) + " axes do not span three dimensions");
  }
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxSensors, kMaxSensors>;
  const Square w = Square::Identity(n, n) - h * gram_inverse * h.transpose();

  const int rows = n - 3;
  v_.setZero(rows, n);
  for (int i = 0; i < rows; ++i) {
    double pivot = w(i, i);
    for (int r = 0; r < i; ++r) pivot -= v_(r, i) * v_(r, i);
    if (!(pivot > kPivotTolerance)) {
      throw ConfigurationError("parity matrix: sensor " + std::to_string(i + 1) +
                               " adds no parity given sensors before it; reorder the axes");
    }
    v_(i, i) = std::sqrt(pivot);
    for (int j = i + 1; j < n; ++j) {
      double value = w(i, j);
      for (int r = 0; r < i; ++r) value -= v_(r, i) * v_(r, j);
      v_(i, j) = value / v_(i, i);
    }
  }
  column_norm_ = v_.colwise().norm().transpose();
}

SensorVector ParityMatrix::fault_isolation(const ParityVector& p) const {
  SensorVector fi = v_.transpose() * p;
  for (int k = 0; k < fi.size(); ++k) fi(k) /= column_norm_(k);
  return fi;
}

double ParityMatrix::fault_direction_angle_deg(int i, int j) const {
  const double c = v_.col(i).dot(v_.col(j)) / (column_norm_(i) * column_norm_(j));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

}  // namespace rimu::fdi
