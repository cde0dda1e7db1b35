#pragma once
// PSA, EPSA and Modified-EPSA, one epoch at a time (sections II.3, II.4 and III of the seed
// paper). Pure: the caller passes the measurements (and the previous epoch's, for the DSD of
// eq. 6); nothing here reads a clock, does I/O or allocates after construction.

#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "fdi/epoch_result.hpp"
#include "fdi/geometry.hpp"
#include "fdi/noise_model.hpp"
#include "fdi/parity_group_table.hpp"
#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

// What Modified-EPSA's DSD (eq. 6) differences.
enum class DsdSignal : std::uint8_t {
  raw,                 // |m_k(t) - m_k(t-1)|, the paper's: the vehicle's own motion shows too
  motion_compensated,  // |dm_k - h_k . dx|, dx fitted to the five sensors that agree best
                       // (the quietest leave-two-out group of dm), so motion cancels
};

struct EpsaSettings {
  static constexpr double kDefaultFalseAlarmProbability = 0.05;  // per group, per epoch
  static constexpr double kDefaultDsdThresholdSigma = 3.0;       // T2 in units of each sensor's sigma

  Method method = Method::modified_epsa;
  double false_alarm_probability = kDefaultFalseAlarmProbability;
  double dsd_threshold_sigma = kDefaultDsdThresholdSigma;
  DsdSignal dsd_signal = DsdSignal::raw;
  // false: only the all-sensor statistics (fd_all, the whitened residuals, the estimate), no
  // group FDs and no verdict (fault_class none). The sequential detector needs no more, and
  // the 28 group FDs are a third of the core's cost.
  bool group_statistics = true;
};

struct EpochInput {
  std::span<const double> measurement_mps2;  // one value per sensor; unavailable ones ignored
  SensorSet available;
  // The previous epoch, for Modified-EPSA's DSD; empty span = none (first epoch).
  std::span<const double> previous_mps2 = {};
  SensorSet previous_available = {};
};

class ExtendedParitySpace {
 public:
  // Throws ConfigurationError: sensor counts that differ, a probability outside (0, 1), a
  // negative or non-finite T2, or a geometry whose full-set groups are degenerate.
  ExtendedParitySpace(const Geometry& geometry, const NoiseModel& noise, const EpsaSettings& settings);

  int sensor_count() const { return n_; }
  const EpsaSettings& settings() const { return settings_; }
  // FD threshold, (m/s^2)^2, of a group of `group_size` sensors; NaN below 4.
  double threshold(int group_size) const;

  // One epoch. `out` is overwritten entirely. measurement_mps2 must hold sensor_count() values
  // (and previous_mps2 the same, or none); a different size throws std::invalid_argument.
  void evaluate(const EpochInput& input, EpochResult& out);

  // Availability tables built so far (cache misses): for tests and benchmarks.
  int table_builds() const { return cache_.builds(); }

  // The last epoch's whitened least-squares residuals w_k (m_k - h_k . x), defined for the
  // sensors in EpochResult::available: the parity vector expressed in sensor space (W m), which
  // the sequential detector accumulates.
  std::span<const double> whitened_residuals() const {
    return std::span(whitened_.data(), static_cast<std::size_t>(n_));
  }

 private:
  void reset(EpochResult& out) const;
  void compute_group_statistics(const ParityGroupTable& table, EpochResult& out) const;
  void classify_epsa(const ParityGroupTable& table, EpochResult& out) const;
  void classify_psa(const ParityGroupTable& table, EpochResult& out) const;
  void apply_dsd(const EpochInput& input, EpochResult& out);
  // dx of eq. (6)'s difference from the best-agreeing sensors; false when too few sensors.
  bool fit_motion(const EpochInput& input, SensorSet both, Eigen::Vector3d& motion_mps2);
  void estimate(const ParityGroupTable& table, const EpochInput& input, EpochResult& out) const;

  int n_ = 0;
  EpsaSettings settings_;
  double reference_sigma_mps2_ = 0.0;
  std::array<double, kMaxSensors> whitening_{};
  std::array<double, kMaxSensors> sigma_mps2_{};
  std::array<Eigen::Vector3d, kMaxSensors> weighted_axes_{};  // w_k h_k
  std::array<Eigen::Vector3d, kMaxSensors> axes_{};
  std::array<double, kMaxSensors + 1> threshold_by_size_{};

  // Per-epoch scratch, members so evaluate() never allocates.
  Eigen::Vector3d fit_all_ = Eigen::Vector3d::Zero();  // least-squares x of all available sensors
  std::array<double, kMaxSensors> whitened_{};         // w_k (m_k - h_k . fit_all_)
  std::array<Eigen::Vector3d, kMaxSensors> moment_{};  // w_k^2 m_k h_k
  Eigen::Vector3d moment_all_ = Eigen::Vector3d::Zero();
  double energy_all_ = 0.0;

  ParityGroupCache cache_;
};

}  // namespace rimu::fdi
