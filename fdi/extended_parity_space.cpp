#include "fdi/extended_parity_space.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fdi/configuration_error.hpp"
#include "fdi/thresholds.hpp"

namespace rimu::fdi {
namespace {

std::array<Eigen::Vector3d, kMaxSensors> weighted(const Geometry& g, const NoiseModel& noise) {
  std::array<Eigen::Vector3d, kMaxSensors> axes{};
  for (int k = 0; k < g.sensor_count(); ++k) axes[static_cast<std::size_t>(k)] = noise.whitening(k) * g.axis(k);
  return axes;
}

// FD = sum m_k^2 - b^T G^-1 b cancels two large numbers when the specific force is large;
// rounding may leave a tiny negative value where the exact one is zero.
double group_fd(double energy, const Eigen::Vector3d& moment, const Symmetric3& gram_inverse) {
  return std::max(0.0, energy - gram_inverse.quadratic(moment));
}

}  // namespace

std::string_view to_string(FaultClass c) {
  switch (c) {
    case FaultClass::none: return "none";
    case FaultClass::fault1: return "fault1";
    case FaultClass::fault2: return "fault2";
    case FaultClass::fault3: return "fault3";
    case FaultClass::unclassified: return "unclassified";
    case FaultClass::not_isolable: return "not_isolable";
    case FaultClass::insufficient_sensors: return "insufficient_sensors";
  }
  return "unknown";
}

std::string_view to_string(Method m) {
  switch (m) {
    case Method::psa: return "psa";
    case Method::epsa: return "epsa";
    case Method::modified_epsa: return "modified-epsa";
  }
  return "unknown";
}

bool parse_method(std::string_view name, Method& out) {
  for (Method m : {Method::psa, Method::epsa, Method::modified_epsa}) {
    if (name == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

ExtendedParitySpace::ExtendedParitySpace(const Geometry& geometry, const NoiseModel& noise,
                                         const EpsaSettings& settings)
    : n_(geometry.sensor_count()), settings_(settings), cache_(weighted(geometry, noise)) {
  if (noise.sensor_count() != n_) {
    throw ConfigurationError(Setting::sensor_sigmas, "EPSA: geometry has " + std::to_string(n_) +
                                                         " sensors but the noise model " +
                                                         std::to_string(noise.sensor_count()));
  }
  if (!std::isfinite(settings.dsd_threshold_sigma) || settings.dsd_threshold_sigma < 0.0) {
    throw ConfigurationError(Setting::dsd_threshold_sigma,
                             "EPSA: DSD threshold T2 = " + std::to_string(settings.dsd_threshold_sigma) +
                                 " sigma must be finite and non-negative");
  }
  reference_sigma_mps2_ = noise.reference_sigma_mps2();
  weighted_axes_ = weighted(geometry, noise);
  for (int k = 0; k < n_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    whitening_[i] = noise.whitening(k);
    sigma_mps2_[i] = noise.sigma_mps2(k);
    axes_[i] = geometry.axis(k);
  }
  threshold_by_size_.fill(kNotEvaluated);
  for (int size = 4; size <= n_; ++size) {
    threshold_by_size_[static_cast<std::size_t>(size)] =
        fd_threshold(settings.false_alarm_probability, size - 3, reference_sigma_mps2_);
  }
  const ParityGroupTable& full = cache_.table(SensorSet::first(n_));
  if (!full.all_usable || (n_ >= 5 && !full.without_one_usable) || (n_ >= 6 && !full.without_two_usable)) {
    throw ConfigurationError(Setting::parity_groups,
                             "EPSA: some group of the configured axes does not span three dimensions");
  }
}

double ExtendedParitySpace::threshold(int group_size) const {
  if (group_size < 4 || group_size > n_) return kNotEvaluated;
  return threshold_by_size_[static_cast<std::size_t>(group_size)];
}

void ExtendedParitySpace::evaluate(const EpochInput& input, EpochResult& out) {
  if (static_cast<int>(input.measurement_mps2.size()) != n_ ||
      (!input.previous_mps2.empty() && static_cast<int>(input.previous_mps2.size()) != n_)) {
    throw std::invalid_argument("EPSA: epoch with " + std::to_string(input.measurement_mps2.size()) +
                                " measurements for " + std::to_string(n_) + " sensors");
  }
  reset(out);

  SensorSet available = input.available & SensorSet::first(n_);
  for (int k : available) {
    if (!std::isfinite(input.measurement_mps2[static_cast<std::size_t>(k)])) out.non_finite = out.non_finite.with(k);
  }
  available = available.without(out.non_finite);
  out.available = available;
  out.sensors_in_use = available.size();
  if (out.sensors_in_use <= 3) {
    out.epsa_class = out.fault_class = FaultClass::insufficient_sensors;
    return;
  }

  const ParityGroupTable& table = cache_.table(available);
  // FD is invariant under m -> m - H x0 (W H = 0). Working on residuals of the full-set fit
  // keeps sum m_k^2 - b^T G^-1 b from cancelling two numbers of the size of gravity squared,
  // which would otherwise cost precision for low-noise sensors.
  moment_all_.setZero();
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    moment_all_ += (whitening_[i] * input.measurement_mps2[i]) * weighted_axes_[i];
  }
  fit_all_ = table.all_usable ? table.all.times(moment_all_) : Eigen::Vector3d::Zero();
  moment_all_.setZero();
  energy_all_ = 0.0;
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    whitened_[i] = whitening_[i] * input.measurement_mps2[i] - weighted_axes_[i].dot(fit_all_);
    moment_[i] = whitened_[i] * weighted_axes_[i];
    moment_all_ += moment_[i];
    energy_all_ += whitened_[i] * whitened_[i];
  }

  if (!settings_.group_statistics) {
    if (table.all_usable) {
      out.fd_all = group_fd(energy_all_, moment_all_, table.all);
      out.threshold_all = threshold(table.size);
    }
    estimate(table, input, out);
    return;
  }
  compute_group_statistics(table, out);
  if (settings_.method == Method::psa) {
    classify_psa(table, out);
  } else {
    classify_epsa(table, out);
    out.fault_class = out.epsa_class;
    out.isolated = out.epsa_isolated;
    if (settings_.method == Method::modified_epsa) apply_dsd(input, out);
  }
  estimate(table, input, out);
}

// Field by field rather than `out = EpochResult{}`: the result is over a kilobyte, most of it
// the pair table, and building a temporary to copy it costs as much as the FD arithmetic.
void ExtendedParitySpace::reset(EpochResult& out) const {
  out.method = settings_.method;
  out.available = out.non_finite = out.detecting_groups = out.epsa_isolated = out.dsd_flagged = out.isolated = {};
  out.sensors_in_use = out.fdn = out.fdn2 = 0;
  out.fd_all = out.threshold_all = out.threshold_without_one = out.threshold_without_two = kNotEvaluated;
  out.fd_without.fill(kNotEvaluated);
  const auto pairs = static_cast<std::size_t>(n_ * (n_ - 1) / 2);
  std::fill_n(out.fd_without_pair.begin(), pairs, kNotEvaluated);
  out.epsa_class = out.fault_class = FaultClass::none;
  out.fault_estimate_mps2.fill(0.0);
  out.specific_force_valid = false;
  out.specific_force_mps2.setZero();
  out.specific_force_covariance.setZero();
}

void ExtendedParitySpace::compute_group_statistics(const ParityGroupTable& table, EpochResult& out) const {
  const int size = table.size;
  if (table.all_usable) {
    out.fd_all = group_fd(energy_all_, moment_all_, table.all);
    out.threshold_all = threshold(size);
  }
  if (table.without_one_usable) {
    out.threshold_without_one = threshold(size - 1);
    for (int i : table.available) {
      const auto ui = static_cast<std::size_t>(i);
      const double energy = energy_all_ - whitened_[ui] * whitened_[ui];
      const double fd = group_fd(energy, moment_all_ - moment_[ui], table.without[ui]);
      out.fd_without[ui] = fd;
      if (fd > out.threshold_without_one) out.detecting_groups = out.detecting_groups.with(i);
    }
    out.fdn = out.detecting_groups.size();
  }
  if (table.without_two_usable) {
    out.threshold_without_two = threshold(size - 2);
    for (int j : table.available) {
      const auto uj = static_cast<std::size_t>(j);
      const double energy_j = energy_all_ - whitened_[uj] * whitened_[uj];
      const Eigen::Vector3d moment_j = moment_all_ - moment_[uj];
      for (int i : table.available) {
        if (i >= j) break;
        const auto ui = static_cast<std::size_t>(i);
        const auto p = static_cast<std::size_t>(pair_index(i, j));
        out.fd_without_pair[p] =
            group_fd(energy_j - whitened_[ui] * whitened_[ui], moment_j - moment_[ui], table.without_pair[p]);
      }
    }
  }
}

void ExtendedParitySpace::classify_epsa(const ParityGroupTable& table, EpochResult& out) const {
  const int size = table.size;
  if (!table.without_one_usable) {
    // Four sensors (or a degenerate subset): one parity degree of freedom, detection only.
    out.epsa_class = (table.all_usable && out.fd_all > out.threshold_all) ? FaultClass::not_isolable : FaultClass::none;
    return;
  }
  const bool double_isolable = table.without_two_usable;
  if (out.fdn == 0) {
    out.epsa_class = FaultClass::none;
  } else if (out.fdn == size - 1) {
    // 4.1: the one group that stays quiet is the one without the faulty sensor.
    out.epsa_class = FaultClass::fault1;
    out.epsa_isolated = table.available.without(out.detecting_groups);
  } else if (out.fdn == size) {
    // 4.2: the quietest leave-two-out group excludes the faulty pair.
    out.epsa_class = double_isolable ? FaultClass::fault2 : FaultClass::not_isolable;
    if (double_isolable) {
      double best = std::numeric_limits<double>::infinity();
      for (int j : table.available) {
        for (int i : table.available) {
          if (i >= j) break;
          const double fd = out.fd_without_pair[static_cast<std::size_t>(pair_index(i, j))];
          if (fd < best) {
            best = fd;
            out.epsa_isolated = SensorSet{i, j};
          }
        }
      }
    }
  } else if (out.fdn == 2) {
    // 4.3: only the groups that drop one of the two faults detect; they name the pair.
    out.epsa_class = double_isolable ? FaultClass::fault3 : FaultClass::not_isolable;
    if (double_isolable) out.epsa_isolated = out.detecting_groups;
  } else {
    out.epsa_class = FaultClass::unclassified;
  }
}

void ExtendedParitySpace::classify_psa(const ParityGroupTable& table, EpochResult& out) const {
  if (!table.all_usable || !(out.fd_all > out.threshold_all)) {
    out.fault_class = out.epsa_class = FaultClass::none;
    return;
  }
  if (table.size < 5) {
    out.fault_class = out.epsa_class = FaultClass::not_isolable;
    return;
  }
  // FI_k = (W m)_k / sqrt(W_kk), with W m the least-squares residual.
  const Eigen::Vector3d x = table.all.times(moment_all_);  // ~0: whitened_ are residuals already
  double best = -1.0;
  int best_sensor = -1;
  for (int k : table.available) {
    const auto i = static_cast<std::size_t>(k);
    const double residual = whitened_[i] - weighted_axes_[i].dot(x);
    const double w_kk = 1.0 - table.all.quadratic(weighted_axes_[i]);
    const double fi = std::abs(residual) / std::sqrt(std::max(w_kk, 1e-300));
    if (fi > best) {
      best = fi;
      best_sensor = k;
    }
  }
  out.fault_class = out.epsa_class = FaultClass::fault1;
  out.isolated = out.epsa_isolated = SensorSet{best_sensor};
}

bool ExtendedParitySpace::fit_motion(const EpochInput& input, SensorSet both, Eigen::Vector3d& motion_mps2) {
  if (both.size() < 6) return false;
  const ParityGroupTable& table = cache_.table(both);
  if (!table.without_two_usable) return false;
  std::array<double, kMaxSensors> delta{};
  std::array<Eigen::Vector3d, kMaxSensors> moment{};
  Eigen::Vector3d moment_all = Eigen::Vector3d::Zero();
  double energy_all = 0.0;
  for (int k : both) {
    const auto i = static_cast<std::size_t>(k);
    delta[i] = whitening_[i] * (input.measurement_mps2[i] - input.previous_mps2[i]);
    moment[i] = delta[i] * weighted_axes_[i];
    moment_all += moment[i];
    energy_all += delta[i] * delta[i];
  }
  double best = std::numeric_limits<double>::infinity();
  for (int j : both) {
    const auto uj = static_cast<std::size_t>(j);
    for (int i : both) {
      if (i >= j) break;
      const auto ui = static_cast<std::size_t>(i);
      const auto p = static_cast<std::size_t>(pair_index(i, j));
      const Eigen::Vector3d b = moment_all - moment[ui] - moment[uj];
      const double fd = energy_all - delta[ui] * delta[ui] - delta[uj] * delta[uj] - table.without_pair[p].quadratic(b);
      if (fd < best) {
        best = fd;
        motion_mps2 = table.without_pair[p].times(b);
      }
    }
  }
  return true;
}

void ExtendedParitySpace::apply_dsd(const EpochInput& input, EpochResult& out) {
  if (input.previous_mps2.empty()) return;
  const SensorSet both = out.available & input.previous_available;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();
  if (settings_.dsd_signal == DsdSignal::motion_compensated) fit_motion(input, both, motion);
  for (int k : both) {
    const auto i = static_cast<std::size_t>(k);
    const double dsd = std::abs(input.measurement_mps2[i] - input.previous_mps2[i] - axes_[i].dot(motion));
    if (dsd > settings_.dsd_threshold_sigma * sigma_mps2_[i]) out.dsd_flagged = out.dsd_flagged.with(k);
  }
  out.fdn2 = out.dsd_flagged.size();
  if (out.sensors_in_use < 6 || out.fdn2 != 2) return;
  // Fig. 6: FDN = 6 with two sensors jumping is a double fault EPSA took for a single one;
  // FDN = 2 is a wide-angle double fault, for which the DSD pair is the better witness.
  if (out.epsa_class == FaultClass::fault1) {
    out.fault_class = FaultClass::fault2;
    out.isolated = out.dsd_flagged;
  } else if (out.epsa_class == FaultClass::fault3) {
    out.isolated = out.dsd_flagged;
  }
}

void ExtendedParitySpace::estimate(const ParityGroupTable& table, const EpochInput& input, EpochResult& out) const {
  const Symmetric3* gram_inverse = nullptr;
  Eigen::Vector3d moment = moment_all_;
  for (int k : out.isolated) moment -= moment_[static_cast<std::size_t>(k)];
  if (out.isolated.empty()) {
    if (table.size >= 3) gram_inverse = &table.all;
  } else if (out.isolated.size() == 1) {
    const auto k = static_cast<std::size_t>(out.isolated.lowest());
    if (table.without_invertible[k]) gram_inverse = &table.without[k];
  } else if (out.isolated.size() == 2) {
    const int i = out.isolated.lowest();
    const int j = out.isolated.without(i).lowest();
    const auto p = static_cast<std::size_t>(pair_index(i, j));
    if (table.without_pair_invertible[p]) gram_inverse = &table.without_pair[p];
  }
  if (gram_inverse == nullptr) return;
  out.specific_force_valid = true;
  out.specific_force_mps2 = fit_all_ + gram_inverse->times(moment);
  out.specific_force_covariance = reference_sigma_mps2_ * reference_sigma_mps2_ * gram_inverse->matrix();
  // With the isolated sensors' faults as free parameters, the least-squares fit reproduces
  // them exactly, so each fault is its sensor's residual against the estimate from the rest.
  for (int k : out.isolated) {
    const auto i = static_cast<std::size_t>(k);
    out.fault_estimate_mps2[i] = input.measurement_mps2[i] - axes_[i].dot(out.specific_force_mps2);
  }
}

}  // namespace rimu::fdi
