#include "fdi/health/sequential_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "fdi/configuration_error.hpp"
#include "fdi/symmetric3.hpp"
#include "fdi/thresholds.hpp"

namespace rimu::fdi {
namespace {

constexpr int kGeometryCapacity = 8;

// Cumulative sums are re-based this often so that a bias accumulated for months still
// differences to full precision.
constexpr std::int64_t kRebaseEpochs = std::int64_t{1} << 20;

double dot(const ParityArray& a, const ParityArray& b, int m) {
  double s = 0.0;
  for (int i = 0; i < m; ++i) s += a[static_cast<std::size_t>(i)] * b[static_cast<std::size_t>(i)];
  return s;
}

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
  range_gate_threshold_ = chi_square_threshold(settings.consistency_probability, 3);
  noise_threshold_ =
      chi_square_threshold(settings.false_detection_per_epoch, (kRingSize - 1) / kPersistenceSegments - 1);
  // The step's position is one more free parameter: another fits better than the onset when its
  // misfit is lower by more than chi-square with one dof allows at 5 %.
  step_position_threshold_ = chi_square_threshold(0.05, 1);
  spread_threshold_[0] = std::numeric_limits<double>::infinity();
  for (std::size_t dof = 1; dof < spread_threshold_.size(); ++dof)
    spread_threshold_[dof] = chi_square_threshold(settings.consistency_probability, static_cast<int>(dof));
  restart();
}

void SequentialDetector::restart() {
  run_length_ = 0;
  cumulative_[static_cast<std::size_t>(head_)] = Accumulated{};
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
  g.parity_dimension = 0;
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  for (int k : available)
    gram += weighted_axes_[static_cast<std::size_t>(k)] * weighted_axes_[static_cast<std::size_t>(k)].transpose();
  Symmetric3 inverse;
  if (!invert_symmetric(gram, inverse)) return g;
  // W = I - H (H^T H)^-1 H^T on the whitened axes; Gram-Schmidt on its columns gives an
  // orthonormal basis of its range, the rows of V (any such basis gives the same statistics).
  std::array<std::array<double, kMaxSensors>, kMaxSensors> w{};
  for (int i : available) {
    for (int j : available) {
      const auto& hi = weighted_axes_[static_cast<std::size_t>(i)];
      const auto& hj = weighted_axes_[static_cast<std::size_t>(j)];
      w[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = (i == j ? 1.0 : 0.0) - hi.dot(inverse.times(hj));
    }
  }
  std::array<std::array<double, kMaxSensors>, kMaxParityDimension> basis{};
  const int wanted = available.size() - 3;
  for (int k : available) {
    if (g.parity_dimension == wanted) break;
    std::array<double, kMaxSensors> u = w[static_cast<std::size_t>(k)];
    for (int pass = 0; pass < 2; ++pass) {
      for (int r = 0; r < g.parity_dimension; ++r) {
        const auto& b = basis[static_cast<std::size_t>(r)];
        double projection = 0.0;
        for (int i : available) projection += b[static_cast<std::size_t>(i)] * u[static_cast<std::size_t>(i)];
        for (int i : available) u[static_cast<std::size_t>(i)] -= projection * b[static_cast<std::size_t>(i)];
      }
    }
    double norm_sq = 0.0;
    for (int i : available) norm_sq += u[static_cast<std::size_t>(i)] * u[static_cast<std::size_t>(i)];
    if (norm_sq < 1e-6) continue;
    const double scale = 1.0 / std::sqrt(norm_sq);
    for (int i : available) u[static_cast<std::size_t>(i)] *= scale;
    basis[static_cast<std::size_t>(g.parity_dimension++)] = u;
  }
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    g.parity_column[i].fill(0.0);
    double norm_sq = 0.0;
    for (int r = 0; r < g.parity_dimension; ++r) {
      const double v = basis[static_cast<std::size_t>(r)][i];
      g.parity_column[i][static_cast<std::size_t>(r)] = v;
      norm_sq += v * v;
    }
    g.w_diag[i] = norm_sq;
    g.inverse_w_diag[i] = 1.0 / norm_sq;
  }
  return g;
}

namespace {

// S_t = V R_t V^T of one epoch (lower triangle of the first m rows), from the sensors' parity
// columns and variances, with the parity vector p_t = V r_t added to p. One loop for both
// paths: the fixed-size one passes m as a constant, so it unrolls.
template <class Square, class Vector>
void parity_covariance(std::size_t m, SensorSet available, const std::array<ParityArray, kMaxSensors>& columns,
                       std::span<const double> residuals, const std::array<double, kMaxSensors>& variance, Square& s,
                       Vector& p) {
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    const ParityArray& v = columns[i];
    for (std::size_t a = 0; a < m; ++a) {
      p[a] += residuals[i] * v[a];
      const double va = variance[i] * v[a];
      for (std::size_t b = 0; b <= a; ++b) s[a][b] += va * v[b];
    }
  }
}

template <std::size_t M>
using Fixed = std::array<std::array<double, M>, M>;

// Per sensor, this epoch's v_k^T S^-1 p (its step of z) and v_k^T S^-1 v_k (the information on a
// fault of k), whose ratio step^2 / information is its per-epoch single-fault GLR.
// Left uninitialised: filled for the sensors in use, and an epoch without alignment uncertainty
// (most of them at rest) does not pay for zeroing it.
struct SensorTerms {
  std::array<double, kMaxSensors> step;
  std::array<double, kMaxSensors> information;
};

// S^-1 (packed) and S^-1 p for a parity dimension known at compile time, so every loop unrolls:
// the weighed path runs every epoch under motion and is most of its cost. By S = L D L^T
// (L unit lower), S^-1 = L^-T D^-1 L^-1: one division per row and no square root, which is
// the chain of latencies a Cholesky factor would add. False when S is not numerically positive
// definite.
// Each sensor's terms come from the same factor: with t = L^-1 v_k, v_k^T S^-1 v_k = sum t^2 / d
// and v_k^T S^-1 p = t . (D^-1 L^-1 p), a forward substitution each instead of a bilinear form
// on S^-1 (which, seven times per epoch, was the weighed epoch's largest cost after S^-1 itself).
template <std::size_t M>
bool weigh_fixed(SensorSet available, const std::array<ParityArray, kMaxSensors>& columns,
                 std::span<const double> residuals, const std::array<double, kMaxSensors>& variance,
                 PackedSymmetric& s_inverse, SensorTerms& terms) {
  Fixed<M> s{};
  std::array<double, M> p{};
  parity_covariance(M, available, columns, residuals, variance, s, p);
  Fixed<M> l{};
  std::array<double, M> diagonal{};
  std::array<double, M> inverse_d{};
  for (std::size_t j = 0; j < M; ++j) {
    std::array<double, M> ld{};  // l_jk d_k
    double d = s[j][j];
    for (std::size_t k = 0; k < j; ++k) {
      ld[k] = l[j][k] * diagonal[k];
      d -= l[j][k] * ld[k];
    }
    if (!(d > 1e-12 * s[j][j])) return false;
    diagonal[j] = d;
    inverse_d[j] = 1.0 / d;
    for (std::size_t i = j + 1; i < M; ++i) {
      double e = s[i][j];
      for (std::size_t k = 0; k < j; ++k) e -= l[i][k] * ld[k];
      l[i][j] = e * inverse_d[j];
    }
  }
  Fixed<M> li{};  // L^-1, unit lower
  for (std::size_t c = 0; c < M; ++c) {
    li[c][c] = 1.0;
    for (std::size_t i = c + 1; i < M; ++i) {
      double e = 0.0;
      for (std::size_t k = c; k < i; ++k) e -= l[i][k] * li[k][c];
      li[i][c] = e;
    }
  }
  std::array<double, M> y{};  // D^-1 L^-1 p
  for (std::size_t i = 0; i < M; ++i) {
    for (std::size_t k = 0; k <= i; ++k) y[i] += li[i][k] * p[k];
    y[i] *= inverse_d[i];
  }
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    const ParityArray& v = columns[i];
    std::array<double, M> t{};
    double information = 0.0;
    double step = 0.0;
    for (std::size_t r = 0; r < M; ++r) {
      double e = v[r];
      for (std::size_t c = 0; c < r; ++c) e -= l[r][c] * t[c];
      t[r] = e;
      information += e * e * inverse_d[r];
      step += e * y[r];
    }
    terms.step[i] = step;
    terms.information[i] = information;
  }
  for (std::size_t r = 0; r < M; ++r) {
    for (std::size_t c = 0; c <= r; ++c) {
      double e = 0.0;
      for (std::size_t k = r; k < M; ++k) e += li[k][r] * inverse_d[k] * li[k][c];
      s_inverse[static_cast<std::size_t>(packed_index(static_cast<int>(r), static_cast<int>(c)))] = e;
    }
  }
  return true;
}

// The same for any parity dimension (more sensors than the cone's seven), with loops on m.
bool weigh_any(int m, SensorSet available, const std::array<ParityArray, kMaxSensors>& columns,
               std::span<const double> residuals, const std::array<double, kMaxSensors>& variance,
               PackedSymmetric& s_inverse, SensorTerms& terms) {
  PackedCholesky::Dense s{};
  ParityArray solved{};
  parity_covariance(static_cast<std::size_t>(m), available, columns, residuals, variance, s, solved);
  PackedCholesky factor;
  if (!factor.factor(s, m)) return false;
  factor.solve(solved);
  factor.inverse(s_inverse);
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    terms.step[i] = dot(columns[i], solved, m);
    terms.information[i] = packed_bilinear(s_inverse, m, columns[i], columns[i]);
  }
  return true;
}

// S_t^-1 and each sensor's terms, by the fixed-size path for the parity dimensions of 4 to 7 sensors.
bool weigh(int m, SensorSet available, const std::array<ParityArray, kMaxSensors>& columns,
           std::span<const double> residuals, const std::array<double, kMaxSensors>& variance,
           PackedSymmetric& s_inverse, SensorTerms& terms) {
  switch (m) {
    case 1: return weigh_fixed<1>(available, columns, residuals, variance, s_inverse, terms);
    case 2: return weigh_fixed<2>(available, columns, residuals, variance, s_inverse, terms);
    case 3: return weigh_fixed<3>(available, columns, residuals, variance, s_inverse, terms);
    case 4: return weigh_fixed<4>(available, columns, residuals, variance, s_inverse, terms);
    default: return weigh_any(m, available, columns, residuals, variance, s_inverse, terms);
  }
}

}  // namespace

// This epoch's S_t^-1 p_t (as z = V^T S_t^-1 p_t) and S_t^-1 added to the running sums. With
// no alignment uncertainty S_t = sigma^2 I, and the sums are the plain residual sums / sigma^2.
void SequentialDetector::accumulate(const ResidualGeometry& g, std::span<const double> residuals, double noise_scale,
                                    std::span<const double> alignment_sigma_mps2,
                                    std::span<const double> measurements_mps2, Accumulated& now,
                                    const Accumulated& previous) const {
  const int m = g.parity_dimension;
  const int packed = m * (m + 1) / 2;
  const double base = reference_variance_ * noise_scale;
  std::array<double, kMaxSensors> variance{};
  double largest = base;
  bool uniform = true;
  bool moving = false;
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    const double a = i < alignment_sigma_mps2.size() ? alignment_sigma_mps2[i] * whitening_[i] : 0.0;
    // A non-finite or negative uncertainty is no information about the alignment: the sensor's own.
    const double extra = std::isfinite(a) ? a * a : 0.0;
    variance[i] = base + extra;
    largest = std::max(largest, variance[i]);
    uniform = uniform && extra == 0.0;
    moving = moving || extra >= kDynamicShare * (base + extra);
  }
  now.dynamic = previous.dynamic + (moving ? 1 : 0);
  now.range = previous.range;
  now.information = previous.information;
  now.measured = previous.measured;
  if (measurements_mps2.size() >= static_cast<std::size_t>(n_)) {
    // The estimate's information form, so a window's estimate is one 3x3 solve of differences.
    for (int k : g.available) {
      const auto i = static_cast<std::size_t>(k);
      const double inverse_variance = uniform ? 1.0 / base : 1.0 / variance[i];
      const double u = whitening_[i] * measurements_mps2[i] * inverse_variance;
      for (std::size_t a = 0; a < 3; ++a) now.range[a] += u * weighted_axes_[i](static_cast<Eigen::Index>(a));
      now.information[i] += inverse_variance;
    }
    ++now.measured;
  }
  PackedSymmetric s_inverse;
  SensorTerms terms;
  // Cannot fail for positive variances; if it does, weigh uniformly.
  if (!uniform && weigh(m, g.available, g.parity_column, residuals, variance, s_inverse, terms)) {
    for (int e = 0; e < packed; ++e)
      now.q[static_cast<std::size_t>(e)] =
          previous.q[static_cast<std::size_t>(e)] + s_inverse[static_cast<std::size_t>(e)];
    for (int k : g.available) {
      const auto i = static_cast<std::size_t>(k);
      const double step = terms.step[i];
      const double information = terms.information[i];
      now.z[i] = previous.z[i] + step;
      now.single[i] = previous.single[i] + (information > 0.0 ? step * step / information : 0.0);
    }
    now.c = previous.c + 1.0 / largest;
    now.nonuniform = previous.nonuniform + 1;
    return;
  }
  std::copy_n(previous.q.begin(), packed, now.q.begin());
  const double inverse = 1.0 / base;
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    now.z[i] = previous.z[i] + residuals[i] * inverse;
    now.single[i] = previous.single[i] + residuals[i] * residuals[i] * inverse * g.inverse_w_diag[i];
  }
  for (int a = 0; a < m; ++a) now.q[static_cast<std::size_t>(packed_index(a, a))] += inverse;
  now.c = previous.c + inverse;
  now.nonuniform = previous.nonuniform;
}

double SequentialDetector::exact_statistic(const ResidualGeometry& g, const Window& w) const {
  const int m = g.parity_dimension;
  ParityArray y{};
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    for (int a = 0; a < m; ++a)
      y[static_cast<std::size_t>(a)] += w.z[i] * g.parity_column[i][static_cast<std::size_t>(a)];
  }
  PackedCholesky q;
  if (!q.factor(w.q, m)) return 0.0;
  return q.inverse_quadratic(y);
}

const SequentialDecision& SequentialDetector::update(SensorSet available, std::span<const double> residuals,
                                                     double noise_scale, std::span<const double> alignment_sigma_mps2,
                                                     std::span<const double> measurements_mps2) {
  if (available != current_) {
    current_ = available;
    restart();
  }
  SequentialDecision& d = decision_;
  d = SequentialDecision{};
  const int size = available.size();
  if (size < 4) return d;
  const ResidualGeometry& g = geometry_for(available);
  const int m = g.parity_dimension;
  if (m < 1) return d;

  // Append this epoch to the running sums.
  const auto previous = static_cast<std::size_t>(head_);
  head_ = (head_ + 1) % kRingSize;
  Accumulated& now = cumulative_[static_cast<std::size_t>(head_)];
  accumulate(g, residuals, noise_scale, alignment_sigma_mps2, measurements_mps2, now, cumulative_[previous]);
  ++run_length_;
  const int packed = m * (m + 1) / 2;
  if (run_length_ % kRebaseEpochs == 0) {
    const Accumulated base = entry(kRingSize - 1);
    for (auto& e : cumulative_) {
      for (int k : available) e.z[static_cast<std::size_t>(k)] -= base.z[static_cast<std::size_t>(k)];
      for (int k : available) e.single[static_cast<std::size_t>(k)] -= base.single[static_cast<std::size_t>(k)];
      for (int i = 0; i < packed; ++i) e.q[static_cast<std::size_t>(i)] -= base.q[static_cast<std::size_t>(i)];
      e.c -= base.c;
      e.nonuniform -= base.nonuniform;
      e.dynamic -= base.dynamic;
      for (std::size_t a = 0; a < 3; ++a) e.range[a] -= base.range[a];
      for (int k : available)
        e.information[static_cast<std::size_t>(k)] -= base.information[static_cast<std::size_t>(k)];
      e.measured -= base.measured;
    }
  }

  // |z|^2 / c bounds D from above (exact when every epoch of the window had uniform R), so
  // only the windows past the threshold on the bound need the Cholesky solve.
  const double detect = detect_threshold_[static_cast<std::size_t>(size - 3)];
  std::array<double, kMaxSensors> strongest{};  // max over windows of z_k^2 / c, per sensor
  int detected = 0;
  for (int w = 0; w < kWindowCount; ++w) {
    const int window = kWindowsEpochs[static_cast<std::size_t>(w)];
    if (run_length_ < window) break;
    const Accumulated& base = entry(window);
    const double c = now.c - base.c;
    const double inverse_c = 1.0 / c;
    double energy = 0.0;
    for (int k : available) {
      const auto i = static_cast<std::size_t>(k);
      const double delta = now.z[i] - base.z[i];
      const double delta_sq = delta * delta;
      energy += delta_sq;
      strongest[i] = std::max(strongest[i], delta_sq * inverse_c);
    }
    if (!(energy > detect * c)) continue;
    Window& candidate = detected_[static_cast<std::size_t>(detected)];
    candidate.epochs = window;
    for (int k : available)
      candidate.z[static_cast<std::size_t>(k)] =
          now.z[static_cast<std::size_t>(k)] - base.z[static_cast<std::size_t>(k)];
    for (int i = 0; i < packed; ++i)
      candidate.q[static_cast<std::size_t>(i)] =
          now.q[static_cast<std::size_t>(i)] - base.q[static_cast<std::size_t>(i)];
    candidate.d = now.nonuniform == base.nonuniform ? energy * inverse_c : exact_statistic(g, candidate);
    candidate.dynamic = now.dynamic != base.dynamic;
    if (candidate.d > detect) ++detected;
  }
  const double evidence_scale = 1.0 / detect;
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    d.evidence[i] = strongest[i] * g.inverse_w_diag[i] * evidence_scale;
  }
  if (detected > 0) {
    d.detected = true;
    decide(g, detected, d);
  } else {
    // A noise increase has no mean for the windows to see: its own test may isolate it on epochs
    // no window detects, and such an epoch counts as detected (else its confirmation under motion
    // restarts at each; MH_03 at 100 Hz / 10 Hz took 4.5 s).
    isolate_noisy(g, d);
  }
  if (d.detected && d.isolate.empty() && size == 4) d.not_isolable = true;
  return d;
}

// The window with the largest D is the maximum-likelihood onset (an older window dilutes the
// fault with healthy epochs, a newer one throws evidence away); its verdict names the suspects.
// It may isolate only if the fault persists in it; if it does not (too short, or magnitudes
// that jump within it), the next-best windows are asked in turn, so a ramp, whose longest
// window is not constant, is still isolated on a shorter one.
void SequentialDetector::decide(const ResidualGeometry& g, int detected, SequentialDecision& d) {
  std::array<int, kWindowCount> order{};
  for (int i = 0; i < detected; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.begin() + detected, [this](int a, int b) {
    return detected_[static_cast<std::size_t>(a)].d > detected_[static_cast<std::size_t>(b)].d;
  });
  SensorSet suspects;
  for (int rank = 0; rank < detected; ++rank) {
    const Window& w = detected_[static_cast<std::size_t>(order[static_cast<std::size_t>(rank)])];
    const Verdict verdict = judge(g, w, d);
    if (rank == 0) {
      suspects = d.suspects;
      d.not_isolable = verdict == Verdict::not_isolable;
    }
    if (verdict != Verdict::isolate) break;
    if (long_enough(w, d) && persists(g, w, d.isolate)) {
      d.window_epochs = w.epochs;
      // The largest-D window is the maximum-likelihood onset, also when a longer one isolates.
      d.onset_epochs = std::min(w.epochs, detected_[static_cast<std::size_t>(order[0])].epochs);
      d.dynamic_window = w.dynamic;
      d.transient = false;
      break;
    }
    // Refused on epochs the alignment dominated: a manoeuvre's artefact, said as `dynamics`. At
    // rest a refused window is only evidence still building, and the suspect names its hypothesis.
    if (w.dynamic) d.transient = true;
    d.isolate = {};
    d.kind = FaultClass::none;
    d.confidence = 0.0;
    d.fault_estimate_mps2.fill(0.0);
    d.fault_sigma_mps2.fill(0.0);
  }
  d.suspects = suspects;
  if (d.isolate.empty()) isolate_noisy(g, d);
}

// A noise increase has no mean for the windows to find, but one sensor's per-epoch magnitudes
// spread far more than the others', in every segment of the longest window: its excess
// variance persists. Each segment's spread (the per-epoch GLRs of the sensor less the
// segment's one-magnitude GLR, chi-square with its epochs - 1 when healthy) must pass the
// detection level and be kNoiseDominance times every other sensor's; an artefact sits in one
// segment, and a flight's under-reported alignment error inflates every sensor's alike.
// And its excess is white: on the real flights (200 Hz / 40 Hz) a vibration the alignment
// under-reports made one sensor's magnitudes spread as much, but with their sign alternating
// from epoch to epoch (content at the nodes' Nyquist rate), a lag-one autocorrelation near -1;
// one drifting over tens of epochs (content near the sampling rate, aliased) is near +1
// (kNoiseWhiteness).
void SequentialDetector::isolate_noisy(const ResidualGeometry& g, SequentialDecision& d) const {
  constexpr int kSegmentEpochs = (kRingSize - 1) / kPersistenceSegments;
  if (g.available.size() < 5 || run_length_ < kRingSize - 1) return;
  // A segment's spread is at most its per-epoch GLRs' sum, so a sensor can pass in every segment
  // only if that sum over the whole window passes the level four times: most epochs stop here.
  const Accumulated& now = entry(0);
  const Accumulated& window_start = entry(kRingSize - 1);
  const double least = kPersistenceSegments * noise_threshold_;
  bool possible = false;
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    possible = possible || now.single[i] - window_start.single[i] > least;
  }
  if (!possible) return;
  std::array<double, kMaxSensors> weakest{};
  weakest.fill(std::numeric_limits<double>::infinity());
  std::array<double, kMaxSensors> others{};  // per sensor, the largest other spread over segments relative to it
  for (int s = 0; s < kPersistenceSegments; ++s) {
    const Accumulated& newer = entry(s * kSegmentEpochs);
    const Accumulated& older = entry((s + 1) * kSegmentEpochs);
    std::array<double, kMaxSensors> spread{};
    for (int k : g.available) {
      const auto i = static_cast<std::size_t>(k);
      spread[i] = newer.single[i] - older.single[i] - window_glr(g, newer, older, k, k, false);
    }
    for (int k : g.available) {
      const auto i = static_cast<std::size_t>(k);
      weakest[i] = std::min(weakest[i], spread[i]);
      for (int j : g.available)
        if (j != k) others[i] = std::max(others[i], spread[static_cast<std::size_t>(j)] / spread[i]);
    }
  }
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    if (!(weakest[i] > noise_threshold_) || !(others[i] * kNoiseDominance <= 1.0)) continue;
    if (!(std::abs(lag_one_correlation(g, k)) <= kNoiseWhiteness)) continue;
    d.detected = true;
    d.isolate = SensorSet{k};
    d.kind = FaultClass::fault1;
    d.window_epochs = kRingSize - 1;
    d.onset_epochs = d.window_epochs;
    // Under motion an oscillating artefact can dominate one sensor for a window: confirmed.
    d.dynamic_window = entry(0).dynamic != entry(kRingSize - 1).dynamic;
    d.transient = false;
    d.confidence = 1.0;
    d.suspects = d.isolate;
    return;
  }
}

// The lag-one autocorrelation of sensor k's per-epoch magnitudes (each over its own sigma) over
// the longest window: an epoch's is its one-epoch GLR's square root, signed as its residual.
double SequentialDetector::lag_one_correlation(const ResidualGeometry& g, int k) const {
  const auto i = static_cast<std::size_t>(k);
  std::array<double, kRingSize - 1> score{};
  double mean = 0.0;
  for (int t = 0; t < kRingSize - 1; ++t) {
    const Accumulated& cur = entry(t);
    const Accumulated& before = entry(t + 1);
    const double u = std::copysign(std::sqrt(window_glr(g, cur, before, k, k, false)), cur.z[i] - before.z[i]);
    score[static_cast<std::size_t>(t)] = u;
    mean += u;
  }
  mean /= static_cast<double>(kRingSize - 1);
  double lagged = 0.0, squares = 0.0;
  for (int t = 0; t < kRingSize - 1; ++t) {
    const double u = score[static_cast<std::size_t>(t)] - mean;
    squares += u * u;
    if (t + 1 < kRingSize - 1) lagged += u * (score[static_cast<std::size_t>(t + 1)] - mean);
  }
  return squares > 0.0 ? lagged / squares : 0.0;
}

namespace {

// The GLR of a constant fault on one sensor (j < 0) or a pair, from z_F and M_FF = V_F^T Q V_F,
// with the magnitudes and their variances (whitened units).
struct FaultFit {
  double glr = 0.0;
  std::array<double, 2> magnitude{};
  std::array<double, 2> variance{};
  bool valid = false;
};

FaultFit fit_fault(double zi, double zj, double mii, double mij, double mjj, bool pair) {
  FaultFit f;
  if (!pair) {
    if (!(mii > 0.0)) return f;
    f.glr = zi * zi / mii;
    f.magnitude[0] = zi / mii;
    f.variance[0] = 1.0 / mii;
    f.valid = true;
    return f;
  }
  const double det = mii * mjj - mij * mij;
  // A pair whose fault directions are parallel cannot be told apart from one sensor.
  if (!(det > 1e-12 * mii * mjj)) return f;
  const double a = mjj / det, b = -mij / det, c = mii / det;
  f.magnitude = {a * zi + b * zj, b * zi + c * zj};
  f.glr = zi * f.magnitude[0] + zj * f.magnitude[1];
  f.variance = {a, c};
  f.valid = true;
  return f;
}

}  // namespace

namespace {

constexpr int kTerms = 5;  // the local trend: 1, tau, tau^2, tau^3, the step

// The specific force's estimate over the epochs between two ring entries (information form),
// with its information matrix; false when they do not span 3-D.
bool range_estimate(const std::array<double, 3>& range, const std::array<double, kMaxSensors>& information,
                    SensorSet available, const std::array<Eigen::Vector3d, kMaxSensors>& axes, Eigen::Vector3d& mean,
                    Symmetric3& covariance) {
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  for (int k : available) {
    const auto i = static_cast<std::size_t>(k);
    gram += information[i] * axes[i] * axes[i].transpose();
  }
  if (!invert_symmetric(gram, covariance)) return false;
  mean = covariance.times(Eigen::Vector3d(range[0], range[1], range[2]));
  return true;
}

std::array<double, 3> difference(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

std::array<double, kMaxSensors> difference(const std::array<double, kMaxSensors>& a,
                                           const std::array<double, kMaxSensors>& b) {
  std::array<double, kMaxSensors> d{};
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

Symmetric3 sum(const Symmetric3& a, const Symmetric3& b, double scale) {
  return {scale * (a.xx + b.xx), scale * (a.xy + b.xy), scale * (a.xz + b.xz),
          scale * (a.yy + b.yy), scale * (a.yz + b.yz), scale * (a.zz + b.zz)};
}

}  // namespace

// The onset step seen in the range space: a fault that began with the window moves the
// specific force's estimate from the epochs before the window (all healthy) to the window's by
// a_F b, where b is the fault and a_k = G_window^-1 N_k h_k its sensors' shares; motion moves it
// too. Where the epochs before hold still, their mean predicts the window's (constant_step);
// where they move, a local trend on each side of the onset does (trend_step). Epochs the
// aligner weighed, or without measurements, turn the evidence off (parity alone).
SequentialDetector::RangeStep SequentialDetector::range_step(const ResidualGeometry& g, int window_epochs) const {
  const auto before =
      static_cast<int>(std::min<std::int64_t>(kRingSize - 1 - window_epochs, run_length_ - window_epochs));
  if (before < kMinimumTrendEpochs) return {};
  const Accumulated& now = entry(0);
  const Accumulated& first = entry(window_epochs + before);
  if (now.measured - first.measured != window_epochs + before) return {};
  // An epoch weighed by an alignment uncertainty is one the aligner saw the signal move in:
  // neither prediction is trusted over it (real flights, rimu-mc's timing error).
  if (now.nonuniform != first.nonuniform) return {};
  const RangeStep step = constant_step(g, window_epochs, before);
  return step.valid ? step : trend_step(g, window_epochs, before);
}

// The prediction by the mean of the epochs before the window, good where the specific force
// holds still over them: their two halves must agree (chi-square, 3 dof), and the covariance
// of the jump is widened by how much they disagree (at least their noise), so motion that the
// halves show is not taken for a step.
SequentialDetector::RangeStep SequentialDetector::constant_step(const ResidualGeometry& g, int window_epochs,
                                                                int before) const {
  RangeStep step;
  const int half = before / 2;
  if (half < kMinimumPredictionEpochs) return step;
  const Accumulated& now = entry(0);
  const Accumulated& onset = entry(window_epochs);
  const Accumulated& middle = entry(window_epochs + half);
  const Accumulated& first = entry(window_epochs + 2 * half);
  Eigen::Vector3d after_mean, late_mean, early_mean;
  Symmetric3 after_cov, late_cov, early_cov;
  const auto after_information = difference(now.information, onset.information);
  if (!range_estimate(difference(now.range, onset.range), after_information, g.available, weighted_axes_, after_mean,
                      after_cov) ||
      !range_estimate(difference(onset.range, middle.range), difference(onset.information, middle.information),
                      g.available, weighted_axes_, late_mean, late_cov) ||
      !range_estimate(difference(middle.range, first.range), difference(middle.information, first.information),
                      g.available, weighted_axes_, early_mean, early_cov))
    return step;
  Symmetric3 halves_inverse;
  if (!invert_symmetric(sum(late_cov, early_cov, 1.0).matrix(), halves_inverse)) return step;
  const double disagreement = halves_inverse.quadratic(late_mean - early_mean);
  if (!(disagreement < range_gate_threshold_)) return step;
  // The prediction is the mean of both halves; its own covariance a quarter of their sum.
  const Eigen::Vector3d predicted = 0.5 * (late_mean + early_mean);
  const Symmetric3 prediction_cov = sum(late_cov, early_cov, 0.25);
  const double widening = std::max(1.0, disagreement / 3.0);
  if (!invert_symmetric(sum(after_cov, prediction_cov, widening).matrix(), step.inverse_covariance)) return step;
  const Eigen::Vector3d jump = after_mean - predicted;
  step.jump = {jump.x(), jump.y(), jump.z()};
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    step.effect[i] = after_cov.times(after_information[i] * weighted_axes_[i]);
  }
  step.valid = true;
  return step;
}

// The prediction by a local trend, where the specific force moves: one cubic through the
// epochs on both sides of the onset, with the jump a step at the onset (the window's first
// epoch at tau = +0.5, the one before it at -0.5), fitted to the per-epoch estimates of the
// specific force. Up to 24 epochs on each side, the same number once the window is that long,
// so the motion's even orders beyond the cubic are orthogonal to the step there (a short
// window's fewer epochs after the onset reach less far, where those orders are small), and a
// guard of epochs either side of the onset left out, so a window that begins an epoch or two
// off the fault's true onset still measures all of the step. Only for uniformly weighed epochs: each epoch's
// information is n_t G (G = sum h_k h_k^T), so the normal equations are M (x) G with M the
// 5 x 5 moments of n_t over (1, tau, tau^2, tau^3, step), one pass over the ring's per-epoch
// differences. A constant fault moves the step by a_k b exactly (the step's column is the
// fault's), and not the cubic. The fit's misfit (the motion beyond a cubic, or a fault that
// began inside the span) turns the evidence off beyond chi-square and widens the jump's
// covariance by its excess otherwise.
SequentialDetector::RangeStep SequentialDetector::trend_step(const ResidualGeometry& g, int window_epochs,
                                                             int before) const {
  RangeStep step;
  const int guard = std::min(kTrendGuardEpochs, window_epochs - 1);
  const int after = std::min(window_epochs - guard, kTrendSpanEpochs);
  const int prior = std::min(before - guard, kTrendSpanEpochs);
  if (after < 1 || prior < kMinimumTrendEpochs || after + prior < kTerms + 1) return step;
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  for (int k : g.available)
    gram += weighted_axes_[static_cast<std::size_t>(k)] * weighted_axes_[static_cast<std::size_t>(k)].transpose();
  Symmetric3 gram_inverse;
  if (!invert_symmetric(gram, gram_inverse)) return step;
  Eigen::Matrix<double, kTerms, kTerms> moments = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  Eigen::Matrix<double, kTerms, 3> sums = Eigen::Matrix<double, kTerms, 3>::Zero();
  double energy = 0.0;
  const auto sensor = static_cast<std::size_t>(g.available.lowest());
  const int newest = window_epochs - guard - after;
  for (int t = newest; t < window_epochs + guard + prior; ++t) {
    if (t == window_epochs - guard) t = window_epochs + guard;
    const Accumulated& later = entry(t);
    const Accumulated& earlier = entry(t + 1);
    const double n = later.information[sensor] - earlier.information[sensor];
    if (!(n > 0.0)) return step;
    const Eigen::RowVector3d r(later.range[0] - earlier.range[0], later.range[1] - earlier.range[1],
                               later.range[2] - earlier.range[2]);
    const double tau = window_epochs - t - 0.5;
    const Eigen::Matrix<double, kTerms, 1> basis(1.0, tau, tau * tau, tau * tau * tau, tau > 0.0 ? 1.0 : 0.0);
    moments.noalias() += n * basis * basis.transpose();
    sums.noalias() += basis * r;
    energy += gram_inverse.quadratic(r.transpose()) / n;
  }
  const Eigen::LDLT<Eigen::Matrix<double, kTerms, kTerms>> solver(moments);
  if (solver.info() != Eigen::Success || !solver.isPositive()) return step;
  const Eigen::Matrix<double, kTerms, 3> coefficients = solver.solve(sums);  // times G^-1: the fit
  Eigen::Matrix<double, kTerms, 1> unit = Eigen::Matrix<double, kTerms, 1>::Zero();
  unit(kTerms - 1) = 1.0;
  const double step_variance_scale = solver.solve(unit)(kTerms - 1);
  double explained = 0.0;
  for (int a = 0; a < kTerms; ++a) explained += sums.row(a).dot(gram_inverse.times(coefficients.row(a).transpose()));
  const double misfit = std::max(0.0, energy - explained);
  const int dof = 3 * (after + prior - kTerms);
  if (!(step_variance_scale > 0.0) || !(misfit < spread_threshold_[static_cast<std::size_t>(dof)])) return step;
  const double widening = std::max(1.0, misfit / dof);
  if (!invert_symmetric(widening * step_variance_scale * gram_inverse.matrix(), step.inverse_covariance)) return step;
  if (step_elsewhere(gram_inverse, static_cast<int>(sensor), window_epochs, newest, after + prior + 2 * guard, guard))
    return step;
  const Eigen::Vector3d jump = gram_inverse.times(coefficients.row(kTerms - 1).transpose());
  step.jump = {jump.x(), jump.y(), jump.z()};
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    step.effect[i] = gram_inverse.times(weighted_axes_[i]);
  }
  step.valid = true;
  return step;
}

// Whether the fault's step sits elsewhere than at the window's onset: the same cubic-and-step
// fit over the contiguous span (guard included), with the step tried at every other epoch
// boundary that leaves kMinimumTrendEpochs on each side. A window that begins well before or
// after the fault's onset (the windows are 25 % apart, and noise moves the largest D) puts the
// step where it is not, and the trend's jump is then biased in a way the parity magnitudes are
// not (they are the window's mean, diluted alike): such a window is judged on parity alone.
// The step's moments are suffix sums over the span, so each candidate costs one 5 x 5 solve.
bool SequentialDetector::step_elsewhere(const Symmetric3& gram_inverse, int sensor, int window_epochs, int first,
                                        int count, int guard) const {
  std::array<double, kRingSize> information{};
  std::array<double, kRingSize> time{};
  std::array<Eigen::Vector3d, kRingSize> range{};
  Eigen::Matrix<double, kTerms, kTerms> moments = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  Eigen::Matrix<double, kTerms, 3> sums = Eigen::Matrix<double, kTerms, 3>::Zero();
  double energy = 0.0;
  const auto k = static_cast<std::size_t>(sensor);
  for (int e = 0; e < count; ++e) {
    const auto i = static_cast<std::size_t>(e);
    const Accumulated& later = entry(first + e);
    const Accumulated& earlier = entry(first + e + 1);
    information[i] = later.information[k] - earlier.information[k];
    time[i] = window_epochs - (first + e) - 0.5;
    range[i] = Eigen::Vector3d(later.range[0] - earlier.range[0], later.range[1] - earlier.range[1],
                               later.range[2] - earlier.range[2]);
    const double tau = time[i];
    const Eigen::Matrix<double, kTerms - 1, 1> basis(1.0, tau, tau * tau, tau * tau * tau);
    moments.topLeftCorner<kTerms - 1, kTerms - 1>().noalias() += information[i] * basis * basis.transpose();
    sums.topRows<kTerms - 1>().noalias() += basis * range[i].transpose();
    energy += gram_inverse.quadratic(range[i]) / information[i];
  }
  // Epoch e is after the step when e < boundary (the ring runs newest first).
  auto misfit = [&](const Eigen::Matrix<double, kTerms, kTerms>& m, const Eigen::Matrix<double, kTerms, 3>& b) {
    const Eigen::LDLT<Eigen::Matrix<double, kTerms, kTerms>> solver(m);
    if (solver.info() != Eigen::Success || !solver.isPositive()) return std::numeric_limits<double>::infinity();
    const Eigen::Matrix<double, kTerms, 3> c = solver.solve(b);
    double explained = 0.0;
    for (int a = 0; a < kTerms; ++a) explained += b.row(a).dot(gram_inverse.times(c.row(a).transpose()));
    return energy - explained;
  };
  double at_onset = std::numeric_limits<double>::infinity();
  double elsewhere = std::numeric_limits<double>::infinity();
  Eigen::Matrix<double, kTerms - 1, 1> step_moments = Eigen::Matrix<double, kTerms - 1, 1>::Zero();
  Eigen::RowVector3d step_sum = Eigen::RowVector3d::Zero();
  double step_information = 0.0;
  for (int boundary = 1; boundary < count; ++boundary) {
    const auto i = static_cast<std::size_t>(boundary - 1);
    const double tau = time[i];
    step_moments += information[i] * Eigen::Matrix<double, kTerms - 1, 1>(1.0, tau, tau * tau, tau * tau * tau);
    step_sum += range[i].transpose();
    step_information += information[i];
    const double boundary_tau = 0.5 * (time[i] + time[i + 1]);
    const bool onset = std::abs(boundary_tau) < 0.25;
    if (!onset && (boundary < kMinimumTrendEpochs || count - boundary < kMinimumTrendEpochs)) continue;
    if (!onset && boundary % 2 != 0) continue;
    Eigen::Matrix<double, kTerms, kTerms> m = moments;
    m.block<kTerms - 1, 1>(0, kTerms - 1) = step_moments;
    m.block<1, kTerms - 1>(kTerms - 1, 0) = step_moments.transpose();
    m(kTerms - 1, kTerms - 1) = step_information;
    Eigen::Matrix<double, kTerms, 3> b = sums;
    b.row(kTerms - 1) = step_sum;
    const double fit = misfit(m, b);
    if (onset) {
      at_onset = fit;
    } else if (std::abs(boundary_tau) > guard) {
      elsewhere = std::min(elsewhere, fit);
    }
  }
  return at_onset - elsewhere > step_position_threshold_;
}

// How far a fault of b_i on sensor i and b_j on j (whitened; j == i for a single) misses the
// onset's range-space step: chi-square with 3 dof when it is the fault; 0 with no step to judge.
double SequentialDetector::range_misfit(const RangeStep& step, int i, double b_i, int j, double b_j) const {
  if (!step.valid) return 0.0;
  const bool pair = i != j;
  Eigen::Vector3d miss =
      Eigen::Vector3d(step.jump[0], step.jump[1], step.jump[2]) - b_i * step.effect[static_cast<std::size_t>(i)];
  if (pair) miss -= b_j * step.effect[static_cast<std::size_t>(j)];
  return step.inverse_covariance.quadratic(miss);
}

// The GLR of a constant fault on i (and j, for a pair) over the epochs between two ring entries.
double SequentialDetector::window_glr(const ResidualGeometry& g, const Accumulated& cur, const Accumulated& before,
                                      int i, int j, bool pair) const {
  const int m = g.parity_dimension;
  const auto ui = static_cast<std::size_t>(i);
  const auto uj = static_cast<std::size_t>(j);
  const ParityArray& vi = g.parity_column[ui];
  const ParityArray& vj = g.parity_column[uj];
  double mii = 0.0, mij = 0.0, mjj = 0.0;
  if (cur.nonuniform == before.nonuniform) {
    const double c = cur.c - before.c;
    mii = c * g.w_diag[ui];
    mij = c * dot(vi, vj, m);
    mjj = c * g.w_diag[uj];
  } else {
    const int packed = m * (m + 1) / 2;
    PackedSymmetric q{};
    for (int e = 0; e < packed; ++e)
      q[static_cast<std::size_t>(e)] = cur.q[static_cast<std::size_t>(e)] - before.q[static_cast<std::size_t>(e)];
    mii = packed_bilinear(q, m, vi, vi);
    mij = packed_bilinear(q, m, vi, vj);
    mjj = packed_bilinear(q, m, vj, vj);
  }
  return fit_fault(cur.z[ui] - before.z[ui], cur.z[uj] - before.z[uj], mii, mij, mjj, pair).glr;
}

// EPSA's group structure on the window. R(F) = D - GLR(F), the parity the group without F
// still shows, is the evidence against "F is the faulty set". The best-scoring hypothesis is
// isolated when it fits (R below its chi-square bound) and every competitor scores worse by
// the decision margin; competitors are all other singles and pairs, except the pairs that
// contain an isolated single (they fit trivially). Margins, not absolute rejections, because
// some explanations are close: on the cone a double fault of neighbours 1-2 leaves only 6.7 %
// of its parity unexplained by the pair 3-7 (docs/fdi.md).
SequentialDetector::Verdict SequentialDetector::judge(const ResidualGeometry& g, const Window& w,
                                                      SequentialDecision& d) const {
  const int size = g.available.size();
  if (size < 5) return Verdict::inconclusive;
  const int m = g.parity_dimension;
  // M = V^T Q V on the sensors: Q v_k per sensor, then the products needed.
  std::array<ParityArray, kMaxSensors> qv{};
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    for (int a = 0; a < m; ++a) {
      double s = 0.0;
      for (int b = 0; b < m; ++b)
        s += w.q[static_cast<std::size_t>(packed_index(a, b))] * g.parity_column[i][static_cast<std::size_t>(b)];
      qv[i][static_cast<std::size_t>(a)] = s;
    }
  }
  std::array<double, kMaxSensors> m_diag{};
  // Per hypothesis, the parity it leaves unexplained (`_fit`, what its chi-square bound judges)
  // and its score: that plus how badly its fault predicts the onset's range-space step.
  std::array<double, kMaxSensors> single{};
  std::array<double, kMaxSensors> single_fit{};
  const RangeStep step = range_step(g, w.epochs);
  int best_single = -1;
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    m_diag[i] = dot(g.parity_column[i], qv[i], m);
    const FaultFit fit = fit_fault(w.z[i], 0.0, m_diag[i], 0.0, 0.0, false);
    single_fit[i] = fit.valid ? w.d - fit.glr : std::numeric_limits<double>::infinity();
    single[i] = single_fit[i] + (fit.valid ? range_misfit(step, k, fit.magnitude[0], k, 0.0) : 0.0);
    if (best_single < 0 || single[i] < single[static_cast<std::size_t>(best_single)]) best_single = k;
  }
  const bool pairs_possible = size >= 6;
  std::array<double, kMaxPairs> pair{};
  std::array<double, kMaxPairs> pair_fit{};
  SensorSet best_pair_set;
  double best_pair = std::numeric_limits<double>::infinity();
  double best_pair_fit = best_pair;
  if (pairs_possible) {
    for (int j : g.available) {
      const auto uj = static_cast<std::size_t>(j);
      for (int i : g.available) {
        if (i >= j) break;
        const auto ui = static_cast<std::size_t>(i);
        const auto p = static_cast<std::size_t>(pair_index(i, j));
        const FaultFit fit =
            fit_fault(w.z[ui], w.z[uj], m_diag[ui], dot(g.parity_column[ui], qv[uj], m), m_diag[uj], true);
        pair_fit[p] = fit.valid ? w.d - fit.glr : std::numeric_limits<double>::infinity();
        pair[p] = pair_fit[p] + (fit.valid ? range_misfit(step, i, fit.magnitude[0], j, fit.magnitude[1]) : 0.0);
        if (pair[p] < best_pair) {
          best_pair = pair[p];
          best_pair_fit = pair_fit[p];
          best_pair_set = SensorSet{i, j};
        }
      }
    }
  }

  const double best_single_score = single[static_cast<std::size_t>(best_single)];
  const double best_pair_score = best_pair + settings_.pair_penalty;
  const bool choose_single = !pairs_possible || best_single_score <= best_pair_score;
  const SensorSet chosen = choose_single ? SensorSet{best_single} : best_pair_set;
  const double chosen_r = choose_single ? single_fit[static_cast<std::size_t>(best_single)] : best_pair_fit;
  const double chosen_score = choose_single ? best_single_score : best_pair_score;
  d.suspects = chosen;

  // The runner-up among the other hypotheses that fit (a competitor the data already rejects
  // is no reason to wait), excluding, for a single, the pairs that contain it.
  const double single_bound = consistent_threshold_[static_cast<std::size_t>(size - 4)];
  double runner_up = std::numeric_limits<double>::infinity();
  for (int k : g.available) {
    const auto i = static_cast<std::size_t>(k);
    if (!(choose_single && k == best_single) && single_fit[i] < single_bound)
      runner_up = std::min(runner_up, single[i]);
  }
  if (pairs_possible) {
    const double pair_bound = consistent_threshold_[static_cast<std::size_t>(size - 5)];
    for (int j : g.available) {
      for (int i : g.available) {
        if (i >= j) break;
        const SensorSet candidate{i, j};
        if (candidate == chosen || (choose_single && chosen.is_subset_of(candidate))) continue;
        const auto p = static_cast<std::size_t>(pair_index(i, j));
        if (pair_fit[p] < pair_bound) runner_up = std::min(runner_up, pair[p] + settings_.pair_penalty);
      }
    }
  }
  const int dof = size - 3 - chosen.size();
  const bool fits = dof >= 1 && chosen_r < consistent_threshold_[static_cast<std::size_t>(dof)];
  if (!fits) {
    // Nothing the sensors in use can isolate explains it (a double fault with five sensors, or
    // more than two faults).
    return pairs_possible ? Verdict::inconclusive : Verdict::not_isolable;
  }
  if (runner_up - chosen_score < settings_.decision_margin) return Verdict::inconclusive;
  d.isolate = chosen;
  d.kind = choose_single ? FaultClass::fault1 : FaultClass::fault2;
  d.confidence = std::isinf(runner_up) ? 1.0 : 1.0 - std::exp(-0.5 * (runner_up - chosen_score));
  const int bi = chosen.lowest();
  const int bj = choose_single ? bi : chosen.without(bi).lowest();
  const auto ui = static_cast<std::size_t>(bi);
  const auto uj = static_cast<std::size_t>(bj);
  const FaultFit fit =
      fit_fault(w.z[ui], w.z[uj], m_diag[ui], dot(g.parity_column[ui], qv[uj], m), m_diag[uj], !choose_single);
  d.fault_estimate_mps2[ui] = fit.magnitude[0] / whitening_[ui];
  d.fault_sigma_mps2[ui] = std::sqrt(fit.variance[0]) / whitening_[ui];
  if (!choose_single) {
    d.fault_estimate_mps2[uj] = fit.magnitude[1] / whitening_[uj];
    d.fault_sigma_mps2[uj] = std::sqrt(fit.variance[1]) / whitening_[uj];
  }
  return Verdict::isolate;
}

// A fault is isolated on the shortest windows only when every epoch of it carries strong
// evidence: its magnitude over one epoch's sigma (sqrt(L) x the window's) at least
// kStrongPerEpochMagnitude for each isolated sensor. Weaker evidence must span
// kWeakEvidenceWindow epochs, longer than the artefacts of real flights last.
bool SequentialDetector::long_enough(const Window& w, const SequentialDecision& d) {
  if (w.epochs < kMinimumIsolationWindow) return false;
  if (w.epochs >= kWeakEvidenceWindow) return true;
  if (w.dynamic) return false;
  const double per_epoch = std::sqrt(static_cast<double>(w.epochs));
  for (int k : d.isolate) {
    const auto i = static_cast<std::size_t>(k);
    if (!(std::abs(d.fault_estimate_mps2[i]) >= kStrongPerEpochMagnitude * d.fault_sigma_mps2[i] * per_epoch))
      return false;
  }
  return true;
}

// A persistent fault has one magnitude over the window: the per-epoch GLRs of `chosen` (each
// epoch's magnitude free) exceed the window's (one magnitude) by a chi-square with
// |F| (L - 1) degrees of freedom when that holds. One or two large epochs inside an otherwise
// quiet window (an artefact), or a window that began before the onset, exceed it.
bool SequentialDetector::persists(const ResidualGeometry& g, const Window& w, SensorSet chosen) const {
  const int m = g.parity_dimension;
  const bool pair = chosen.size() == 2;
  const int bi = chosen.lowest();
  const int bj = pair ? chosen.without(bi).lowest() : bi;
  const auto ui = static_cast<std::size_t>(bi);
  const auto uj = static_cast<std::size_t>(bj);
  const ParityArray& vi = g.parity_column[ui];
  const ParityArray& vj = g.parity_column[uj];
  // A single's per-epoch GLRs are summed as the epochs come (Accumulated::single); a pair's
  // are fitted here, epoch by epoch.
  double per_epoch = entry(0).single[ui] - entry(w.epochs).single[ui];
  if (pair) {
    per_epoch = 0.0;
    for (int t = 0; t < w.epochs; ++t) per_epoch += window_glr(g, entry(t), entry(t + 1), bi, bj, pair);
  }
  const double whole = fit_fault(w.z[ui], w.z[uj], packed_bilinear(w.q, m, vi, vi), packed_bilinear(w.q, m, vi, vj),
                                 packed_bilinear(w.q, m, vj, vj), pair)
                           .glr;
  const int dof = chosen.size() * (w.epochs - 1);
  if (!(per_epoch - whole < spread_threshold_[static_cast<std::size_t>(dof)])) return false;
  if (w.epochs < kMinimumSegmentedWindow) return true;
  // The same over the window's segments: an error that swings slowly (a manoeuvre the
  // alignment under-reports, correlated over epochs) agrees with each epoch's neighbours but
  // not with the window's other segments, where a persistent fault's magnitude is the same.
  double segmented = 0.0;
  for (int s = 0; s < kPersistenceSegments; ++s) {
    const int newer = s * w.epochs / kPersistenceSegments;
    const int older = (s + 1) * w.epochs / kPersistenceSegments;
    segmented += window_glr(g, entry(newer), entry(older), bi, bj, pair);
  }
  const int segment_dof = chosen.size() * (kPersistenceSegments - 1);
  return segmented - whole < spread_threshold_[static_cast<std::size_t>(segment_dof)];
}

}  // namespace rimu::fdi
