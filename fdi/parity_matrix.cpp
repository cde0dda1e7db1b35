#include "fdi/parity_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/QR>

#include "fdi/configuration_error.hpp"

namespace rimu::fdi {
namespace {

// A diagonal entry of V below this means the leading sensors' parity is degenerate.
constexpr double kPivotTolerance = 1e-10;
constexpr double kRankTolerance = 1e-9;

}  // namespace

ParityMatrix::ParityMatrix(const AxisMatrix& h) {
  const int n = static_cast<int>(h.rows());
  if (n < kMinSensors || n > kMaxSensors) {
    throw ConfigurationError(Setting::sensor_axes, "parity matrix: " + std::to_string(n) + " sensors (need " +
                                                       std::to_string(kMinSensors) + " to " +
                                                       std::to_string(kMaxSensors) + ")");
  }
  // An orthonormal basis N of the left null space of H from a Householder QR (accurate to
  // rounding even for ill-conditioned H, unlike a Cholesky of I - H (H^T H)^-1 H^T), then the
  // one rotation T that makes T N upper trapezoidal: N's leading square block is T^T R.
  const Eigen::MatrixXd dense = h;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr_h(dense);
  const Eigen::MatrixXd r_h = qr_h.matrixQR().topRows(3).triangularView<Eigen::Upper>();
  const double scale = r_h.cwiseAbs().maxCoeff();
  for (int c = 0; c < 3; ++c) {
    if (!(std::abs(r_h(c, c)) > kRankTolerance * scale)) {
      throw ConfigurationError(Setting::sensor_axes,
                               "parity matrix: the " + std::to_string(n) + " axes do not span three dimensions");
    }
  }
  const Eigen::MatrixXd q_h = qr_h.householderQ();
  const int rows = n - 3;
  const Eigen::MatrixXd null_basis = q_h.rightCols(rows).transpose();

  const Eigen::HouseholderQR<Eigen::MatrixXd> qr_lead(null_basis.leftCols(rows));
  const Eigen::MatrixXd q_lead = qr_lead.householderQ();
  Eigen::MatrixXd v = q_lead.transpose() * null_basis;
  for (int i = 0; i < rows; ++i) {
    const double pivot = v(i, i);
    if (!(std::abs(pivot) > kPivotTolerance)) {
      throw ConfigurationError(Setting::sensor_axes, "parity matrix: sensor " + std::to_string(i + 1) +
                                                         " adds no parity given sensors before it; reorder the axes");
    }
    if (pivot < 0.0) v.row(i) *= -1.0;
    for (int j = 0; j < i; ++j) v(i, j) = 0.0;  // exact zeros where rounding left ~1e-17
  }
  v_ = v;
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
