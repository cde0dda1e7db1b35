#pragma once
// A multi-scale windowed GLR on the parity residual: the paper's future work ("less noise in
// the parity vector") done by averaging the residual over the last L epochs, for L = 1, 2,
// 4 ... 64 at once. A persistent fault keeps its full size in the average while the noise
// shrinks as 1/sqrt(L), so small faults are isolated in tens of epochs; L = 1 still catches
// abrupt large faults within a few. Each epoch is weighed by its own covariance
// R_t = diag(sigma_k^2 + a_k,t^2) (a: the timestamp alignment's uncertainty), so an epoch whose
// alignment error swamps what it could tell adds little evidence. In the parity space
// (p_t = V m_t, S_t = V R_t V^T) the window accumulates y = sum S_t^-1 p_t and Q = sum S_t^-1:
//   D      = y^T Q^-1 y                                  (FD of all sensors, chi-square n-3)
//   R(F)   = D - y^T V_F (V_F^T Q V_F)^-1 V_F^T y        (the group without F, chi-square n-3-|F|)
// With R constant these are the plain windowed means' statistics. A set F is isolated when D
// says "fault", R(F) says "F explains it", every other candidate scores worse by a margin,
// and the fault persists: the window is at least 3 epochs long and its per-epoch magnitudes
// agree with one constant (a chi-square test of their spread), so one or two large epochs
// (a landing shock the alignment under-reports) cannot latch anything (docs/fdi.md).
// Beside the parity, each hypothesis is charged how badly its fault explains the onset step
// in the range space: the jump of the specific force's estimate from the epochs before the
// window (its prediction: their mean where they hold still, a local cubic trend through the
// onset where they move; none where the alignment weighed any of them) to the window's
// (range_step; docs/fdi.md section 3). It moves scores and margins only,
// never detection or the fit bounds.
// Pure, no allocation after construction; windows restart whenever the sensor set changes,
// because an average over epochs with different sensors would let motion into the parity.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fdi/epoch_result.hpp"
#include "fdi/geometry.hpp"
#include "fdi/health/packed_symmetric.hpp"
#include "fdi/noise_model.hpp"
#include "fdi/sensor_set.hpp"
#include "fdi/symmetric3.hpp"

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
  int onset_epochs = 0;                // how many epochs ago the fault began, by the windows (0: none)
  SensorSet isolate;                   // what to latch now (empty: nothing conclusive)
  FaultClass kind = FaultClass::none;  // fault1 or fault2 when isolating
  SensorSet suspects;                  // best candidates while evidence builds
  bool not_isolable = false;           // detected, and the sensors in use cannot locate it
  // A window with epochs the alignment dominated named a fault but it did not persist (too short
  // for its strength, or magnitudes that disagree over it): weak evidence, as a manoeuvre's
  // artefact is, not a fault.
  bool transient = false;
  // The isolating window had epochs where the alignment's uncertainty was a noticeable share of
  // some sensor's variance (kDynamicShare): its errors are correlated over epochs there, so the
  // engine confirms the isolation over time before it latches.
  bool dynamic_window = false;
  double confidence = 0.0;  // of `isolate`: 1 - exp(-(score_runner_up - score_best) / 2)
  // Per sensor, the largest single-fault statistic over the windows relative to the detection
  // threshold (0 healthy, >= 1 strong evidence), and the fault estimate of `isolate`.
  std::array<double, kMaxSensors> evidence{};
  std::array<double, kMaxSensors> fault_estimate_mps2{};
  // Standard uncertainty of each fault estimate (1 sigma, m/s^2), from the window's covariances.
  std::array<double, kMaxSensors> fault_sigma_mps2{};
};

class SequentialDetector {
 public:
  // Windows roughly 25 % apart: a fault that began k epochs ago is judged on a window close to
  // k, where its evidence is largest.
  static constexpr int kWindowCount = 16;
  static constexpr std::array<int, kWindowCount> kWindowsEpochs = {1,  2,  3,  4,  5,  6,  8,  10,
                                                                   12, 16, 20, 24, 32, 40, 48, 64};
  // Shorter windows detect (and make suspects) but never isolate: a fault persists, an
  // artefact of one or two epochs does not.
  static constexpr int kMinimumIsolationWindow = 3;
  // And from this length on, the window's magnitude must agree between its segments too (an
  // artefact correlated over epochs swings between them; a persistent fault does not).
  static constexpr int kPersistenceSegments = 4;
  static constexpr int kMinimumSegmentedWindow = 8;
  // Evidence that is strong in every epoch (the window's magnitude at least this many of one
  // epoch's sigmas: a 10 sigma step on the 7-cone is 7.6) may isolate on the shortest window;
  // weaker evidence only on a window of at least kWeakEvidenceWindow epochs. On the real flights
  // the artefacts that latched were 2-6 per-epoch sigmas for 3-12 epochs, as a 5 sigma step is
  // for its first epochs: only its persistence beyond them tells the step (docs/fdi.md section 8).
  static constexpr double kStrongPerEpochMagnitude = 6.0;
  static constexpr int kWeakEvidenceWindow = 16;
  // An epoch is dynamic when the alignment's uncertainty is at least this share of some sensor's
  // variance (a >= sigma / 2): the aligner saw the vehicle move. A window with such an epoch
  // isolates only on kWeakEvidenceWindow epochs or more, whatever its strength.
  static constexpr double kDynamicShare = 0.2;
  // A noise increase: one sensor's spread at least this many times every other's, in every
  // segment of the longest window (on the 7-cone a tenfold sigma makes it about 5 times).
  static constexpr double kNoiseDominance = 3.0;
  // And its per-epoch magnitudes over the longest window no more correlated from one epoch to
  // the next than this: white noise gives 0 with a standard error of 1/8 over 64 epochs; the
  // vibration artefacts that latched healthy nodes through this path on the real flights
  // (200/40, 100/25) were not white (docs/fdi.md section 7).
  static constexpr double kNoiseWhiteness = 0.3;
  // The onset step in the range space for one window: the jump of the specific force's
  // estimate from the epochs before the window to the window's, its inverse covariance, and
  // each sensor's share of a fault's effect on it (a_k: the jump a unit fault on k makes).
  struct RangeStep {
    bool valid = false;
    std::array<double, 3> jump{};
    Symmetric3 inverse_covariance;
    std::array<Eigen::Vector3d, kMaxSensors> effect{};
  };
  // The epochs before a window that predict its specific force: at least this many in each half.
  static constexpr int kMinimumPredictionEpochs = 4;
  // Where they move, a local trend through the onset predicts it: a cubic through at most
  // this many epochs on each side (the motion's fifth order, which does not cancel, grows as the
  // span to the fifth), at least this many before it, and this many left out either side of
  // the onset (the windows are about 25 % apart, so the largest-D one begins near the onset,
  // not at it).
  static constexpr int kTrendSpanEpochs = 24;
  static constexpr int kMinimumTrendEpochs = 4;
  static constexpr int kTrendGuardEpochs = 2;
  // Throws ConfigurationError for probabilities outside (0, 1) or negative margins.
  SequentialDetector(const Geometry& geometry, const NoiseModel& noise, const SequentialSettings& settings);

  void restart();
  // Residuals are whitened (ExtendedParitySpace::whitened_residuals), defined on `available`.
  // noise_scale multiplies sigma^2 (1 unless the noise is estimated online).
  // alignment_sigma_mps2: per sensor, the alignment's 1-sigma uncertainty this epoch, added in
  // quadrature to the sensor's own (empty: none). measurements_mps2: the sensors' values this
  // epoch, for the onset step's range-space evidence (empty: parity alone).
  const SequentialDecision& update(SensorSet available, std::span<const double> whitened_residuals,
                                   double noise_scale = 1.0, std::span<const double> alignment_sigma_mps2 = {},
                                   std::span<const double> measurements_mps2 = {});
  // What the last update() decided (all zero before the first).
  const SequentialDecision& last_decision() const { return decision_; }

 private:
  static constexpr int kRingSize = 65;  // largest window + the baseline
  struct ResidualGeometry {
    SensorSet available;
    int parity_dimension = 0;
    // v_k: sensor k's column of an orthonormal parity matrix V (V H = 0, V V^T = I, whitened).
    std::array<ParityArray, kMaxSensors> parity_column{};
    std::array<double, kMaxSensors> w_diag{};  // |v_k|^2 = W_kk
    std::array<double, kMaxSensors> inverse_w_diag{};
    std::uint64_t last_used = 0;
  };
  // Running sums over the epochs: z = V^T y (y in sensor coordinates, |z| = |y|), Q packed,
  // c = sum of 1 / (largest variance) (so |z|^2 / c bounds D from above, equal when R is
  // uniform), and how many epochs had a non-uniform R (none in a window: Q = c I exactly).
  struct Accumulated {
    std::array<double, kMaxSensors> z{};
    PackedSymmetric q{};
    double c = 0.0;
    std::int64_t nonuniform = 0;
    // Per sensor, the sum of its per-epoch single-fault GLRs (each epoch's magnitude free).
    std::array<double, kMaxSensors> single{};
    std::int64_t dynamic = 0;  // epochs with a sensor kDynamicShare or more alignment uncertainty
    // The range space: sum of h_k u_k / var_k (u the whitened measurement, so the information
    // form of the specific force's estimate), sum of 1 / var_k per sensor, and how many epochs
    // brought measurements.
    std::array<double, 3> range{};
    std::array<double, kMaxSensors> information{};
    std::int64_t measured = 0;
  };
  // One window's sums and statistic.
  struct Window {
    int epochs = 0;
    double d = 0.0;
    std::array<double, kMaxSensors> z{};
    PackedSymmetric q{};
    bool dynamic = false;  // some epoch of it had kDynamicShare alignment uncertainty
  };
  // How one window's scores judged the candidates.
  enum class Verdict : std::uint8_t { inconclusive, not_isolable, isolate };

  const ResidualGeometry& geometry_for(SensorSet available);
  void accumulate(const ResidualGeometry& g, std::span<const double> residuals, double noise_scale,
                  std::span<const double> alignment_sigma_mps2, std::span<const double> measurements_mps2,
                  Accumulated& now, const Accumulated& previous) const;
  double exact_statistic(const ResidualGeometry& g, const Window& w) const;
  RangeStep range_step(const ResidualGeometry& g, int window_epochs) const;
  RangeStep constant_step(const ResidualGeometry& g, int window_epochs, int before) const;
  RangeStep trend_step(const ResidualGeometry& g, int window_epochs, int before) const;
  bool step_elsewhere(const Symmetric3& gram_inverse, int sensor, int window_epochs, int first, int count,
                      int guard) const;
  double range_misfit(const RangeStep& step, int i, double b_i, int j, double b_j) const;
  double window_glr(const ResidualGeometry& g, const Accumulated& cur, const Accumulated& before, int i, int j,
                    bool pair) const;
  void decide(const ResidualGeometry& g, int detected, SequentialDecision& d);
  Verdict judge(const ResidualGeometry& g, const Window& w, SequentialDecision& d) const;
  bool persists(const ResidualGeometry& g, const Window& w, SensorSet chosen) const;
  static bool long_enough(const Window& w, const SequentialDecision& d);
  void isolate_noisy(const ResidualGeometry& g, SequentialDecision& d) const;
  double lag_one_correlation(const ResidualGeometry& g, int k) const;
  const Accumulated& entry(int epochs_ago) const {
    return cumulative_[static_cast<std::size_t>((head_ - epochs_ago + kRingSize) % kRingSize)];
  }

  int n_ = 0;
  SequentialSettings settings_;
  double reference_variance_ = 0.0;
  std::array<double, kMaxSensors> whitening_{};
  std::array<double, 2 * (kRingSize - 1) + 1> spread_threshold_{};  // by dof
  std::array<Eigen::Vector3d, kMaxSensors> weighted_axes_{};
  std::array<double, kMaxSensors + 1> detect_threshold_{};      // by dof
  std::array<double, kMaxSensors + 1> consistent_threshold_{};  // by dof
  double range_gate_threshold_ = 0.0;                           // the prediction's halves agree (3 dof)
  // A segment's spread at the detection level (chi-square, the segment's epochs - 1 dof).
  double noise_threshold_ = 0.0;
  double step_position_threshold_ = 0.0;  // the trend's step is elsewhere (1 dof)

  std::array<Accumulated, kRingSize> cumulative_{};
  std::array<Window, kWindowCount> detected_{};  // scratch: this epoch's detecting windows
  int head_ = 0;
  std::int64_t run_length_ = 0;
  SensorSet current_;
  std::vector<ResidualGeometry> geometries_;  // fixed capacity, allocated once
  std::uint64_t clock_ = 0;
  SequentialDecision decision_;
};

}  // namespace rimu::fdi
