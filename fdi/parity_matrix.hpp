#pragma once
// The parity matrix V of section II.3 and the single-fault PSA quantities built on it:
// p = V m (eq. 3), FD = p^T p (eq. 4), FI_k = v_ck^T p / |v_ck| (eq. 5).
//
// V is the Potter–Suman choice: V H = 0 (definition 1), V V^T = I_{n-3} (definition 2), and
// upper trapezoidal with a positive diagonal (definition 3). Those three fix V uniquely (it is
// the first n-3 rows of the Cholesky factor of the projector W = I - H (H^T H)^-1 H^T), so V
// is deterministic. Every FD and FI is a function of W alone (FD = m^T W m), so none depends on
// which valid V is used; the EPSA engine computes them from W without forming V at all.

#include <Eigen/Core>

#include "fdi/linear_algebra.hpp"

namespace rimu::fdi {

class ParityMatrix {
 public:
  // Throws ConfigurationError when H has fewer than 4 rows, is rank-deficient, or its leading
  // rows are so dependent that the trapezoidal form does not exist in this sensor order.
  explicit ParityMatrix(const AxisMatrix& h);

  int sensor_count() const { return static_cast<int>(v_.cols()); }
  const ParityMatrixStorage& matrix() const { return v_; }

  ParityVector parity(const SensorVector& m) const { return v_ * m; }
  static double fault_detection(const ParityVector& p) { return p.squaredNorm(); }
  // FI_k for every sensor k.
  SensorVector fault_isolation(const ParityVector& p) const;
  // Angle between the fault directions v_ci and v_cj (Table 2's "fault-direction angle").
  double fault_direction_angle_deg(int i, int j) const;

 private:
  ParityMatrixStorage v_;
  SensorVector column_norm_;
};

}  // namespace rimu::fdi
