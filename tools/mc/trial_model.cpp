#include "tools/mc/trial_model.hpp"

#include <Eigen/Geometry>

namespace rimu::mc {

std::string_view to_string(FaultSigns signs) {
  switch (signs) {
    case FaultSigns::same: return "same";
    case FaultSigns::opposite: return "opposite";
    case FaultSigns::random: return "random";
  }
  return "unknown";
}

bool parse_fault_signs(std::string_view text, FaultSigns& out) {
  for (FaultSigns s : {FaultSigns::same, FaultSigns::opposite, FaultSigns::random}) {
    if (text == to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

std::string scenario_label(fdi::SensorSet faulty) {
  if (faulty.empty()) return "none";
  std::string label;
  for (int k : faulty) {
    if (!label.empty()) label += '-';
    label += std::to_string(k + 1);
  }
  return label;
}

TrialModel::TrialModel(const fdi::Geometry& geometry, const TrialConditions& conditions)
    : n_(geometry.sensor_count()), conditions_(conditions) {
  for (int k = 0; k < n_; ++k) axes_[static_cast<std::size_t>(k)] = geometry.axis(k);
  if (conditions.misalignment_mrad > 0.0) {
    // Its own generator, so the realisation does not depend on --seed or on any trial.
    TrialRandom random(conditions.misalignment_seed, ~std::uint64_t{0});
    for (int k = 0; k < n_; ++k) {
      Eigen::Vector3d& h = axes_[static_cast<std::size_t>(k)];
      const Eigen::Vector3d u = h.unitOrthogonal();
      const Eigen::Vector3d v = h.cross(u);
      const double a = random.gaussian();
      const double b = random.gaussian();
      h = (h + 1e-3 * conditions.misalignment_mrad * (a * u + b * v)).normalized();
    }
  }
}

void TrialModel::draw(const FaultScenario& scenario, TrialRandom& random, EpochPair& out) const {
  const double sigma = conditions_.sigma_mps2;
  const Eigen::Vector3d& before = conditions_.specific_force_mps2;
  for (int k = 0; k < n_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    out.previous_mps2[i] = axes_[i].dot(before) + sigma * random.gaussian();
  }
  for (int k = 0; k < n_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    out.current_mps2[i] = sigma * random.gaussian();
  }
  // Motion is drawn after the noise, and always, so that trial i's noise is the same
  // whatever --motion is: EPSA (blind to motion) then decides every trial identically.
  Eigen::Vector3d motion;
  for (int axis = 0; axis < 3; ++axis) motion[axis] = random.gaussian();
  const Eigen::Vector3d after = before + conditions_.motion_sigma_mps2 * motion;
  for (int k = 0; k < n_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    out.current_mps2[i] += axes_[i].dot(after);
  }
  const double magnitude = scenario.fault_to_noise * sigma;
  const int first = scenario.first_sensor();
  for (int k : scenario.faulty) {
    double sign = 1.0;
    switch (scenario.signs) {
      case FaultSigns::same: break;
      case FaultSigns::opposite: sign = (k == first) ? 1.0 : -1.0; break;
      case FaultSigns::random: sign = random.coin() ? 1.0 : -1.0; break;
    }
    out.current_mps2[static_cast<std::size_t>(k)] += sign * magnitude;
  }
}

}  // namespace rimu::mc
