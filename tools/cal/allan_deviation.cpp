#include "tools/cal/allan_deviation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace rimu::cal {
namespace {

std::vector<std::size_t> cluster_sizes(std::size_t samples) {
  std::vector<std::size_t> sizes;
  const std::size_t largest = samples / 10;
  for (double m = 1.0; m <= static_cast<double>(largest); m *= std::pow(10.0, 1.0 / kPointsPerDecade)) {
    const auto size = static_cast<std::size_t>(std::llround(m));
    if (sizes.empty() || size != sizes.back()) sizes.push_back(size);
  }
  return sizes;
}

// Least-squares slope of log(deviation) against log(tau) over the points around i.
double local_slope(std::span<const AllanPoint> curve, std::size_t i) {
  const std::size_t lo = i >= static_cast<std::size_t>(kSlopeWindow) ? i - kSlopeWindow : 0;
  const std::size_t hi = std::min(curve.size() - 1, i + kSlopeWindow);
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  const auto n = static_cast<double>(hi - lo + 1);
  for (std::size_t j = lo; j <= hi; ++j) {
    const double x = std::log(curve[j].tau_s);
    const double y = std::log(curve[j].deviation);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double denominator = n * sxx - sx * sx;
  return denominator > 0.0 ? (n * sxy - sx * sy) / denominator : 0.0;
}

// Each point's estimate weighted by its confidence, 1 / relative_error^2, in log space.
struct WeightedLogMean {
  double sum = 0.0;
  double weight = 0.0;
  std::size_t points = 0;
  void add(double value, double relative_error) {
    const double w = 1.0 / (relative_error * relative_error);
    sum += w * std::log(value);
    weight += w;
    ++points;
  }
  double value() const { return std::exp(sum / weight); }
};

}  // namespace

std::vector<AllanPoint> overlapping_allan_deviation(std::span<const double> series, double sample_period_s) {
  std::vector<AllanPoint> curve;
  const std::size_t n = series.size();
  if (n < kMinSamples) return curve;
  // The phase (running sum) of the series less its mean: a static accelerometer's 9.8 m/s^2
  // would otherwise swamp the differences in the sums' rounding.
  const double mean = std::accumulate(series.begin(), series.end(), 0.0) / static_cast<double>(n);
  std::vector<double> phase(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) phase[i + 1] = phase[i] + (series[i] - mean);
  for (const std::size_t m : cluster_sizes(n)) {
    double sum = 0.0;
    const std::size_t terms = n + 1 - 2 * m;
    for (std::size_t k = 0; k < terms; ++k) {
      const double d = phase[k + 2 * m] - 2.0 * phase[k + m] + phase[k];
      sum += d * d;
    }
    const double md = static_cast<double>(m);
    AllanPoint p;
    p.cluster = m;
    p.tau_s = md * sample_period_s;
    p.deviation = std::sqrt(sum / (2.0 * md * md * static_cast<double>(terms)));
    p.relative_error = 1.0 / std::sqrt(2.0 * (static_cast<double>(n) / md - 1.0));
    curve.push_back(p);
  }
  return curve;
}

NoiseParameters fit_noise_parameters(std::span<const AllanPoint> curve, double sample_period_s) {
  if (curve.size() < 3) throw std::invalid_argument("an Allan curve needs at least 3 points to fit");
  for (const AllanPoint& p : curve) {
    if (!(p.deviation > 0.0)) throw std::invalid_argument("the record is constant: no noise to measure");
  }
  NoiseParameters out;
  const auto minimum = static_cast<std::size_t>(
      std::min_element(curve.begin(), curve.end(),
                       [](const auto& a, const auto& b) { return a.deviation < b.deviation; }) -
      curve.begin());

  // White noise: the -1/2 points up to the minimum (a node's output filter flattens the first
  // few, so they are skipped rather than ending the search).
  WeightedLogMean white;
  for (std::size_t i = 0; i <= minimum; ++i) {
    const double slope = local_slope(curve, i);
    out.steepest_slope = std::min(out.steepest_slope, slope);
    if (slope <= kWhiteSlopeLimit) {
      white.add(curve[i].deviation * std::sqrt(curve[i].tau_s), curve[i].relative_error);
    }
  }
  if (white.points == 0) white.add(curve[0].deviation * std::sqrt(curve[0].tau_s), curve[0].relative_error);
  out.white_points = white.points;
  out.white_density = white.value();
  out.white_sigma = out.white_density / std::sqrt(sample_period_s);

  // Bias instability: resolved only when the curve clearly turns up after its minimum.
  const AllanPoint& low = curve[minimum];
  out.bias_instability.value = low.deviation / kFlickerFloorFactor;
  out.bias_instability_tau_s = low.tau_s;
  out.bias_instability.resolved =
      minimum > 0 &&
      std::any_of(curve.begin() + static_cast<std::ptrdiff_t>(minimum) + 1, curve.end(),
                  [&](const AllanPoint& p) { return p.deviation > low.deviation * (1.0 + 2.0 * low.relative_error); });

  // Rate random walk: K^2 tau / 3 is what is left of the variance once the white term is gone.
  WeightedLogMean walk;
  for (std::size_t i = minimum + 1; i < curve.size(); ++i) {
    const AllanPoint& p = curve[i];
    const double left = p.deviation * p.deviation - out.white_density * out.white_density / p.tau_s;
    if (local_slope(curve, i) >= kRandomWalkSlopeLimit && left >= 0.5 * p.deviation * p.deviation) {
      walk.add(std::sqrt(3.0 * left / p.tau_s), p.relative_error);
    }
  }
  out.random_walk_points = walk.points;
  if (walk.points >= 3) {
    out.random_walk = {walk.value(), true};
  } else {
    const AllanPoint& last = curve.back();
    out.random_walk = {last.deviation * std::sqrt(3.0 / last.tau_s), false};
  }
  return out;
}

}  // namespace rimu::cal
