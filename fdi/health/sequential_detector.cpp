#include "fdi/health/sequential_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fdi/configuration_error.hpp"
#include "fdi/symmetric3.hpp"
#include "fdi/thresholds.hpp"

namespace rimu::fdi {
namespace {

constexpr int kGeometryCapacity = 8;

constexpr std::array<double, SequentialDetector::kWindowCount> inverse_windows() {
  std::array<double, SequentialDetector::kWindowCount> inverse{};
  for (std::size_t w = 0; w < inverse.size(); ++w) inverse[w] = 1.0 / SequentialDetector::kWindowsEpochs[w];
  return inverse;
}
constexpr auto kInverseWindows = inverse_windows();
// Cumulative sums are re-based this often so that a bias accumulated for months still
// differences to full precision.
constexpr std::int64_t kRebaseEpochs = std::int64_t{1} << 20;

}  // namespace

SequentialDetector::SequentialDetector(const Geometry& geometry, const NoiseModel& noise,
                                       const SequentialSettings& settings)
    : n_(geometry.sensor_count()), settings_(settings), geometries_(kGeometryCapacity) {
  if (!(settings.false_detection_per_epoch > 0.0 && settings.false_detection_per_epoch < 1.0)) {
    throw ConfigurationError(Setting::sequential_false_detection_per_epoch,
                             "sequential detector: false-isolation probability per epoch " +
                                 std::to_string(settings.false_detection_per_epoch) + " is outside (0, 1)");
  }
  if (!(settings.consistency_probability > 0.0 && settings.consistency_probability < 1.0)) {
    throw ConfigurationError(Setting::sequential_consistency_probability,
                             "sequential detector: consistency probability " +
                                 std::to_string(settings.consistency_probability) + " is outside (0, 1)");
  }
  // One message for both (it predates the typed setting); the setting tells them apart.
  constexpr const char* kMarginMessage =
      "sequential detector: decision margin and pair penalty must be finite and non-negative";
  if (!(settings.decision_margin >= 0.0) || !std::isfinite(settings.decision_margin)) {
    throw ConfigurationError(Setting::sequential_decision_margin, kMarginMessage);
  }
  if (!(settings.pair_penalty >= 0.0) || !std::isfinite(settings.pair_penalty)) {
    throw ConfigurationError(Setting::sequential_pair_penalty, kMarginMessage);
  }
  reference_variance_ = noise.reference_sigma_mps2() * noise.reference_sigma_mps2();
  for (int k = 0; k < n_; ++k) {
    whitening_[static_cast<std::size_t>(k)] = noise.whitening(k);
    weighted_axes_[static_cast<std::size_t>(k)] = noise.whitening(k) * geometry.axis(k);
  }
  detect_threshold_.fill(std::numeric_limits<double>::infinity());
  consistent_threshold_.fill(std::numeric_limits<double>::infinity());
  for (int dof = 1; dof <= n_ - 3; ++dof) {
    detect_threshold_[static_cast<std::size_t>(dof)] =
        chi_square_threshold(settings.false_detection_per_epoch / kWindowCount, dof);
    consistent_threshold_[static_cast<std::size_t>(dof)] = chi_square_threshold(settings.consistency_probability, dof);
  }
  restart();
}

void SequentialDetector::restart() {
  run_length_ = 0;
  cumulative_[static_cast<std::size_t>(head_)].fill(0.0);
}

const SequentialDetector::ResidualGeometry& SequentialDetector::geometry_for(SensorSet available) {
  ++clock_;
  ResidualGeometry* oldest = &geometries_.front();
  for (auto& g : geometries_) {
    if (g.last_used != 0 && g.available == available) {
      g.last_used = clock_;
      return g;
    }
    if (g.last_used < oldest->last_used) oldest = &g;
  }
  ResidualGeometry& g = *oldest;
  g.available = available;
  g.last_used = clock_;
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  for (int k : available)
    gram += weighted_axes_[static_cast<std::size_t>(k)] * weighted_axes_[static_cast<std::size_t>(k)].transpose();
  Symmetric3 inverse;
  if (!invert_symmetric(gram, inverse)) {
    g.w_diag.fill(0.0);
    return g;
  }
  // W = I - H (H^T H)^-1 H^T on the whitened axes.
  for (int k : available) {
    const auto& h = weighted_axes_[static_cast<std::size_t>(k)];
    g.w_diag[static_cast<std::size_t>(k)] = 1.0 - inverse.quadratic(h);
    g.inverse_w_diag[static_cast<std::size_t>(k)] = 1.0 / g.w_diag[static_cast<std::size_t>(k)];
  }
  for (int j : available) {
    for (int i : available) {
      if (i >= j) break;
      const double wij =
          -weighted_axes_[static_cast<std::size_t>(i)].dot(inverse.times(weighted_axes_[static_cast<std::size_t>(j)]));
      const double a = g.w_diag[static_cast<std::size_t>(i)];
      const double c = g.w_diag[static_cast<std::size_t>(j)];
      const double det = a * c - wij * wij;
      auto& inv = g.pair_inverse[static_cast<std::size_t>(pair_index(i, j))];
      // A pair whose fault directions are parallel cannot be told apart from one sensor.
      if (det > 1e-12 * a * c) {
        inv = {c / det, -wij / det, a / det};
      } else {
        inv = {0.0, 0.0, 0.0};
      }
    }
  }
  return g;
}

const SequentialDecision& SequentialDetector::update(SensorSet available, std::span<const double> residuals,
                                                     double noise_scale) {
  if (available != current_) {
    current_ = available;
    restart();
  }
  SequentialDecision& d = decision_;
  d = SequentialDecision{};
  const int size = available.size();
  if (size < 4) return d;

  // Append this epoch's residual to the cumulative sums.
  const auto previous = static_cast<std::size_t>(head_);
  head_ = (head_ + 1) % kRingSize;
  auto& now = cumulative_[static_cast<std::size_t>(head_)];
  for (int k : available)
    now[static_cast<std::size_t>(k)] =
        cumulative_[previous][static_cast<std::size_t>(k)] + residuals[static_cast<std::size_t>(k)];
  ++run_length_;
  if (run_length_ % kRebaseEpochs == 0) {
    const auto base = cumulative_[static_cast<std::size_t>((head_ + 1) % kRingSize)];
    for (auto& entry : cumulative_) {
      for (int k : available) entry[static_cast<std::size_t>(k)] -= base[static_cast<std::size_t>(k)];
    }
  }

  const ResidualGeometry& g = geometry_for(available);
  const double variance = reference_variance_ * noise_scale;
  const double detect = detect_threshold_[static_cast<std::size_t>(size - 3)];
  // The window with the largest parity energy is the maximum-likelihood onset (an older
  // window dilutes the fault with healthy epochs, a newer one throws evidence away); isolation
  // is judged there alone, so one epoch makes one decision, not one per window.
  std::array<double, kMaxSensors> sum{};
  std::array<double, kMaxSensors> strongest{};  // max over windows of delta^2 / L, per sensor
  double best_statistic = 0.0;
  int best_window = 0;
  const double detect_energy = detect * variance;  // compare energy / L against this: no division
  for (int w = 0; w < kWindowCount; ++w) {
    const int window = kWindowsEpochs[static_cast<std::size_t>(w)];
    if (run_length_ < window) break;
    const auto& base = cumulative_[static_cast<std::size_t>((head_ - window + kRingSize) % kRingSize)];
    const double per_epoch = kInverseWindows[static_cast<std::size_t>(w)];
    double energy = 0.0;
    for (int k : available) {
      const auto i = static_cast<std::size_t>(k);
      const double delta = now[i] - base[i];
      const double delta_sq = delta * delta;
      energy += delta_sq;
      strongest[i] = std::max(strongest[i], delta_sq * per_epoch);
    }
    const double statistic = energy * per_epoch;
    if (statistic > detect_energy && statistic > best_statistic) {
      best_statistic = statistic;
      best_window = window;
    }
  }
  const double evidence_scale = 1.0 / detect_energy;
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    d.evidence[i] = strongest[i] * g.inverse_w_diag[i] * evidence_scale;
  }
  if (best_window > 0) {
    d.detected = true;
    const auto& base = cumulative_[static_cast<std::size_t>((head_ - best_window + kRingSize) % kRingSize)];
    for (int k : available)
      sum[static_cast<std::size_t>(k)] = now[static_cast<std::size_t>(k)] - base[static_cast<std::size_t>(k)];
    isolate(g, best_window, sum, variance, d);
  }
  if (d.detected && d.isolate.empty() && size == 4) d.not_isolable = true;
  return d;
}

// EPSA's group structure on the window sum. R(F), the parity the group without F still
// shows, is the evidence against "F is the faulty set". The best-scoring hypothesis is
// isolated when it fits (R below its chi-square bound) and every competitor scores worse by
// the decision margin; competitors are all other singles and pairs, except the pairs that
// contain an isolated single (they fit trivially). Margins, not absolute rejections, because
// some explanations are close: on the cone a double fault of neighbours 1-2 leaves only 6.7 %
// of its parity unexplained by the pair 3-7 (docs/fdi.md).
void SequentialDetector::isolate(const ResidualGeometry& g, int window, const std::array<double, kMaxSensors>& sum,
                                 double variance, SequentialDecision& d) const {
  const int size = g.available.size();
  if (size < 5) return;
  const double scale = 1.0 / (window * variance);
  double energy = 0.0;
  for (int k : g.available) energy += sum[static_cast<std::size_t>(k)] * sum[static_cast<std::size_t>(k)];
  energy *= scale;

  std::array<double, kMaxSensors> single{};
  int best_single = -1;
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    single[i] = energy - scale * sum[i] * sum[i] * g.inverse_w_diag[i];
    if (best_single < 0 || single[i] < single[static_cast<std::size_t>(best_single)]) best_single = k;
  }
  const bool pairs_possible = size >= 6;
  std::array<double, kMaxPairs> pair{};
  SensorSet best_pair_set;
  double best_pair = std::numeric_limits<double>::infinity();
  if (pairs_possible) {
    for (int j : g.available) {
      const auto uj = static_cast<std::size_t>(j);
      for (int i : g.available) {
        if (i >= j) break;
        const auto ui = static_cast<std::size_t>(i);
        const auto p = static_cast<std::size_t>(pair_index(i, j));
        const auto& inv = g.pair_inverse[p];
        pair[p] = inv[0] == 0.0 ? std::numeric_limits<double>::infinity()
                                : energy - scale * (inv[0] * sum[ui] * sum[ui] + 2.0 * inv[1] * sum[ui] * sum[uj] +
                                                    inv[2] * sum[uj] * sum[uj]);
        if (pair[p] < best_pair) {
          best_pair = pair[p];
          best_pair_set = SensorSet{i, j};
        }
      }
    }
  }

  const double best_single_score = single[static_cast<std::size_t>(best_single)];
  const double best_pair_score = best_pair + settings_.pair_penalty;
  const bool choose_single = !pairs_possible || best_single_score <= best_pair_score;
  const SensorSet chosen = choose_single ? SensorSet{best_single} : best_pair_set;
  const double chosen_r = choose_single ? best_single_score : best_pair;
  const double chosen_score = choose_single ? best_single_score : best_pair_score;
  d.suspects = chosen;

  // The runner-up among the other hypotheses that fit (a competitor the data already rejects
  // is no reason to wait), excluding, for a single, the pairs that contain it.
  const double single_bound = consistent_threshold_[static_cast<std::size_t>(size - 4)];
  double runner_up = std::numeric_limits<double>::infinity();
  for (int k : g.available) {
    const double r = single[static_cast<std::size_t>(k)];
    if (!(choose_single && k == best_single) && r < single_bound) runner_up = std::min(runner_up, r);
  }
  if (pairs_possible) {
    const double pair_bound = consistent_threshold_[static_cast<std::size_t>(size - 5)];
    for (int j : g.available) {
      for (int i : g.available) {
        if (i >= j) break;
        const SensorSet candidate{i, j};
        if (candidate == chosen || (choose_single && chosen.is_subset_of(candidate))) continue;
        const double r = pair[static_cast<std::size_t>(pair_index(i, j))];
        if (r < pair_bound) runner_up = std::min(runner_up, r + settings_.pair_penalty);
      }
    }
  }
  const int dof = size - 3 - chosen.size();
  const bool fits = dof >= 1 && chosen_r < consistent_threshold_[static_cast<std::size_t>(dof)];
  if (!fits) {
    // Nothing the sensors in use can isolate explains it (a double fault with five sensors, or
    // more than two faults).
    if (!pairs_possible) d.not_isolable = true;
    return;
  }
  if (runner_up - chosen_score < settings_.decision_margin) return;
  d.isolate = chosen;
  d.kind = choose_single ? FaultClass::fault1 : FaultClass::fault2;
  d.window_epochs = window;
  d.confidence = std::isinf(runner_up) ? 1.0 : 1.0 - std::exp(-0.5 * (runner_up - chosen_score));
  if (choose_single) {
    const auto i = static_cast<std::size_t>(best_single);
    d.fault_estimate_mps2[i] = sum[i] / (window * g.w_diag[i]) / whitening_[i];
    return;
  }
  const int bi = chosen.lowest();
  const int bj = chosen.without(bi).lowest();
  const auto& inv = g.pair_inverse[static_cast<std::size_t>(pair_index(bi, bj))];
  const auto ui = static_cast<std::size_t>(bi);
  const auto uj = static_cast<std::size_t>(bj);
  d.fault_estimate_mps2[ui] = (inv[0] * sum[ui] + inv[1] * sum[uj]) / window / whitening_[ui];
  d.fault_estimate_mps2[uj] = (inv[1] * sum[ui] + inv[2] * sum[uj]) / window / whitening_[uj];
}

}  // namespace rimu::fdi
