#include "drivers/alignment/interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace rimu::drivers::alignment {
namespace {

// A difference of order n over consecutive samples: binomial weights with alternating signs.
// white_power is the sum of their squares (what white noise of unit variance gives), and
// overlap the sum over lags of the squared autocorrelation of neighbouring differences, which
// sets how fast the mean of their squares settles (2 overlap / m times the squared variance).
struct Difference {
  std::array<double, 5> weights;
  int order;
  double white_power;
  double overlap;
};
constexpr Difference kSecondDifference{{1.0, -2.0, 1.0, 0.0, 0.0}, 2, 6.0, 1.0 + 2.0 * (16.0 + 1.0) / 36.0};
constexpr Difference kFourthDifference{
    {1.0, -4.0, 6.0, -4.0, 1.0}, 4, 70.0, 1.0 + 2.0 * (56.0 * 56.0 + 28.0 * 28.0 + 8.0 * 8.0 + 1.0) / 4900.0};

// The mean square of the signal's part of the last differences: their mean square less what
// the node's noise contributes, less two standard errors of that, so that noise alone gives 0
// and not a small positive figure on every epoch (the price: a signal term below that margin,
// at most about a third of a sigma of interpolation error, is not reported).
double signal_mean_square(const LocalSamples& s, const Difference& d, double noise_variance) {
  const int available = s.count - d.order;
  const int m = std::min(available, kCurvatureDifferences);
  if (m <= 0) return 0.0;
  double sum = 0.0;
  for (int i = s.count - 1 - d.order - (m - 1); i <= s.count - 1 - d.order; ++i) {
    double diff = 0.0;
    for (int j = 0; j <= d.order; ++j)
      diff += d.weights[static_cast<std::size_t>(j)] * s.value_mps2[static_cast<std::size_t>(i + j)];
    sum += diff * diff;
  }
  const double noise = noise_variance * d.white_power;
  const double margin = 2.0 * std::sqrt(2.0 * d.overlap / m);
  return std::max(0.0, sum / m - noise * (1.0 + margin));
}

// Lagrange weights at the epoch (t = 0) through the last `n` samples.
template <std::size_t N>
std::array<double, N> lagrange_weights_at_epoch(const LocalSamples& s) {
  std::array<double, N> w{};
  const int first = s.count - static_cast<int>(N);
  for (std::size_t i = 0; i < N; ++i) {
    const double ti = s.time_s[static_cast<std::size_t>(first) + i];
    double weight = 1.0;
    for (std::size_t j = 0; j < N; ++j) {
      if (j == i) continue;
      const double tj = s.time_s[static_cast<std::size_t>(first) + j];
      weight *= (0.0 - tj) / (ti - tj);
    }
    w[i] = weight;
  }
  return w;
}

// Interpolation through N samples errs by f^(N)(xi) / N! * prod(0 - t_i); the N-th difference
// over the nominal spacing stands in for f^(N) h^N.
template <std::size_t N>
Interpolation through_last(const LocalSamples& s, const Difference& d, double period_s, double noise_variance) {
  const std::array<double, N> w = lagrange_weights_at_epoch<N>(s);
  Interpolation out;
  double power = 0.0;
  double node_product = 1.0;
  double factorial = 1.0;
  const int first = s.count - static_cast<int>(N);
  // Taken relative to the left bracket (the weights sum to 1): samples that are all equal give
  // exactly their value, as a stuck node's do, and the flat-line check compares for equality.
  const double left = s.value_mps2[static_cast<std::size_t>(s.count - 2)];
  out.value_mps2 = left;
  for (std::size_t i = 0; i < N; ++i) {
    out.value_mps2 += w[i] * (s.value_mps2[static_cast<std::size_t>(first) + i] - left);
    power += w[i] * w[i];
    node_product *= std::abs(s.time_s[static_cast<std::size_t>(first) + i]) / period_s;
    factorial *= static_cast<double>(i + 1);
  }
  // A cubic through wild samples (full-scale swings, uneven stamps) can overshoot what any
  // sample can hold: the value handed on stays within the protocol's range (INT32 in units of
  // 1e-6 m/s^2), as the fuzz target's invariant demands.
  constexpr double kFullScale_mps2 = 2147.483647;
  out.value_mps2 = std::clamp(out.value_mps2, -kFullScale_mps2, kFullScale_mps2);
  out.noise_gain = std::sqrt(power);
  out.error_sigma_mps2 = std::sqrt(signal_mean_square(s, d, noise_variance)) * node_product / factorial;
  return out;
}

}  // namespace

Interpolation interpolate(const LocalSamples& s, Interpolant interpolant, double period_s, double node_sigma_mps2) {
  const double noise_variance = std::max(0.0, node_sigma_mps2) * std::max(0.0, node_sigma_mps2);
  Interpolation out = interpolant == Interpolant::kCubic && s.count >= 5
                          ? through_last<4>(s, kFourthDifference, period_s, noise_variance)
                          : through_last<2>(s, kSecondDifference, period_s, noise_variance);
  const auto left = static_cast<std::size_t>(s.count - 2);
  const double dt = s.time_s[left + 1] - s.time_s[left];
  const double slope = (s.value_mps2[left + 1] - s.value_mps2[left]) / dt;
  out.slope_mps3 = std::sqrt(std::max(0.0, slope * slope - 2.0 * noise_variance / (dt * dt)));
  return out;
}

}  // namespace rimu::drivers::alignment
