#pragma once
// Everything one EPSA / Modified-EPSA epoch decided and why, in fixed-size storage so a
// caller can keep one and reuse it every epoch.

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include <Eigen/Core>

#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

// Table 1 / Fig. 4 of the paper, plus the outcomes a reduced sensor set forces.
enum class FaultClass : std::uint8_t {
  none,                  // no group detects (FDN = 0)
  fault1,                // single fault: all groups but one detect (FDN = n-1)
  fault2,                // double fault: every group detects (FDN = n)
  fault3,                // double fault whose parity contributions cancel: only the two groups
                         // that exclude one faulty sensor detect (FDN = 2)
  unclassified,          // any other FDN
  not_isolable,          // detected, but too few sensors remain to say which (4 sensors, or a
                         // double fault with 5)
  insufficient_sensors,  // 3 or fewer sensors: no parity space at all
};

enum class Method : std::uint8_t {
  psa,            // section II.3: FD of all sensors, isolation by the largest |FI_k|
  epsa,           // section II.4
  modified_epsa,  // section III, Fig. 6
};

std::string_view to_string(FaultClass c);
std::string_view to_string(Method m);
// Accepts the to_string names ("psa", "epsa", "modified-epsa").
bool parse_method(std::string_view name, Method& out);

inline constexpr double kNotEvaluated = std::numeric_limits<double>::quiet_NaN();

struct EpochResult {
  Method method = Method::modified_epsa;
  SensorSet available;   // sensors used this epoch (input mask minus non-finite values)
  SensorSet non_finite;  // marked available but NaN or infinite: dropped, not blamed
  int sensors_in_use = 0;

  // FD = p^T p per group, (m/s^2)^2 (whitened to the reference sigma when sigmas differ).
  double fd_all = kNotEvaluated;
  std::array<double, kMaxSensors> fd_without{};  // group without sensor k; NaN if not evaluated
  // Index pair_index(i, j); NaN if not evaluated. Entries past n(n-1)/2 are never written.
  std::array<double, kMaxPairs> fd_without_pair{};
  double threshold_all = kNotEvaluated;
  double threshold_without_one = kNotEvaluated;
  double threshold_without_two = kNotEvaluated;

  // Stage 1, EPSA.
  SensorSet detecting_groups;  // bit k: the group without sensor k is above its threshold
  int fdn = 0;
  FaultClass epsa_class = FaultClass::none;
  SensorSet epsa_isolated;

  // Stage 2, Modified-EPSA: sensors whose |m(t) - m(t-1)| exceeds T2 (eq. 6).
  SensorSet dsd_flagged;
  int fdn2 = 0;

  // Final decision of the configured method.
  FaultClass fault_class = FaultClass::none;
  SensorSet isolated;
  // Least-squares magnitude of each isolated sensor's fault, m/s^2 (0 for others).
  std::array<double, kMaxSensors> fault_estimate_mps2{};

  // Weighted least squares from the sensors in use and not isolated, with its covariance.
  bool specific_force_valid = false;
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d specific_force_covariance = Eigen::Matrix3d::Zero();

  bool detected() const {
    return fault_class == FaultClass::fault1 || fault_class == FaultClass::fault2 ||
           fault_class == FaultClass::fault3 || fault_class == FaultClass::not_isolable;
  }
};

}  // namespace rimu::fdi
