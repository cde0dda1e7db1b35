#pragma once
// A multi-scale windowed GLR on the parity residual: the paper's future work ("less noise in
// the parity vector") done by averaging the residual over the last L epochs, for L = 1, 2,
// 4 ... 64 at once. A persistent fault keeps its full size in the average while the noise
// shrinks as 1/sqrt(L), so small faults are isolated in tens of epochs; L = 1 still catches
// abrupt large faults at once. The statistics are EPSA's groups on the averaged residual:
//   D      = L |r|^2 / sigma^2                     (FD of all sensors, chi-square n-3)
//   R(F)   = D - L r_F^T (W_FF)^-1 r_F / sigma^2    (FD of the group without F, chi-square n-3-|F|)
// A set F is isolated when D says "fault", R(F) says "F explains it" and every other
// candidate of the smallest consistent size does not (docs/fdi.md argues the bounds).
// Pure, no allocation after construction; windows restart whenever the sensor set changes,
// because an average over epochs with different sensors would let motion into the parity.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fdi/epoch_result.hpp"
#include "fdi/geometry.hpp"
#include "fdi/noise_model.hpp"
#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

struct SequentialSettings {
  // Healthy data is isolated at most this often per epoch: spread over the windows
  // (Bonferroni) to set the detection thresholds.
  double false_detection_per_epoch = 1e-8;
  // The isolated hypothesis must itself fit: the group without it shows no more parity than
  // chi-square at this tail probability allows.
  double consistency_probability = 1e-3;
  // And it must beat every competing explanation by this much unexplained parity
  // (13.8 = 2 ln 1000: likelihood odds of a thousand to one).
  double decision_margin = 13.8;
  // Extra unexplained parity charged to a pair, so a single fault is preferred at equal fit
  // (the pair has one more free magnitude, and double faults are rarer).
  double pair_penalty = 10.0;
};

struct SequentialDecision {
  bool detected = false;               // some window's D is above its threshold
  int window_epochs = 0;               // the window that isolated (0: none)
  SensorSet isolate;                   // what to latch now (empty: nothing conclusive)
  FaultClass kind = FaultClass::none;  // fault1 or fault2 when isolating
  SensorSet suspects;                  // best candidates while evidence builds
  bool not_isolable = false;           // detected, and the sensors in use cannot locate it
  double confidence = 0.0;             // of `isolate`: 1 - exp(-(score_runner_up - score_best) / 2)
  // Per sensor, the largest single-fault statistic over the windows relative to the detection
  // threshold (0 healthy, >= 1 strong evidence), and the fault estimate of `isolate`.
  std::array<double, kMaxSensors> evidence{};
  std::array<double, kMaxSensors> fault_estimate_mps2{};
};

class SequentialDetector {
 public:
  // Windows roughly 25 % apart: a fault that began k epochs ago is judged on a window close to
  // k, where its evidence is largest.
  static constexpr int kWindowCount = 16;
  static constexpr std::array<int, kWindowCount> kWindowsEpochs = {1,  2,  3,  4,  5,  6,  8,  10,
                                                                   12, 16, 20, 24, 32, 40, 48, 64};
  // Throws ConfigurationError for probabilities outside (0, 1) or negative margins.
  SequentialDetector(const Geometry& geometry, const NoiseModel& noise, const SequentialSettings& settings);

  void restart();
  // Residuals are whitened (ExtendedParitySpace::whitened_residuals), defined on `available`.
  // noise_scale multiplies sigma^2 (1 unless the noise is estimated online).
  const SequentialDecision& update(SensorSet available, std::span<const double> whitened_residuals,
                                   double noise_scale = 1.0);
  // What the last update() decided (all zero before the first).
  const SequentialDecision& last_decision() const { return decision_; }

 private:
  struct ResidualGeometry {
    SensorSet available;
    std::array<double, kMaxSensors> w_diag{};
    std::array<double, kMaxSensors> inverse_w_diag{};
    // (W_FF)^-1 for each pair, as [a b; b c].
    std::array<std::array<double, 3>, kMaxPairs> pair_inverse{};
    std::uint64_t last_used = 0;
  };
  const ResidualGeometry& geometry_for(SensorSet available);
  void isolate(const ResidualGeometry& g, int window, const std::array<double, kMaxSensors>& sum, double variance,
               SequentialDecision& d) const;

  int n_ = 0;
  SequentialSettings settings_;
  double reference_variance_ = 0.0;
  std::array<double, kMaxSensors> whitening_{};
  std::array<Eigen::Vector3d, kMaxSensors> weighted_axes_{};
  std::array<double, kMaxSensors + 1> detect_threshold_{};      // by dof
  std::array<double, kMaxSensors + 1> consistent_threshold_{};  // by dof

  static constexpr int kRingSize = 65;  // largest window + the baseline
  std::array<std::array<double, kMaxSensors>, kRingSize> cumulative_{};
  int head_ = 0;
  std::int64_t run_length_ = 0;
  SensorSet current_;
  std::vector<ResidualGeometry> geometries_;  // fixed capacity, allocated once
  std::uint64_t clock_ = 0;
  SequentialDecision decision_;
};

}  // namespace rimu::fdi
