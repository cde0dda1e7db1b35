#include "drivers/alignment/lower_envelope_fit.hpp"

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cmath>
#include <limits>

namespace rimu::drivers::alignment {
namespace {

// > 0 when o -> a -> b turns counter-clockwise, i.e. a lies strictly below the chord o-b.
double turn(const EnvelopePoint& o, const EnvelopePoint& a, const EnvelopePoint& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double edge_slope(const EnvelopePoint& a, const EnvelopePoint& b) { return (b.y - a.y) / (b.x - a.x); }

}  // namespace

std::span<const EnvelopePoint> lower_hull(std::span<const EnvelopePoint> points, std::span<EnvelopePoint> scratch) {
  assert(scratch.size() >= points.size());
  std::size_t hull_size = 0;
  for (const EnvelopePoint& p : points) {
    while (hull_size >= 2 && turn(scratch[hull_size - 2], scratch[hull_size - 1], p) <= 0.0) {
      --hull_size;
    }
    scratch[hull_size++] = p;
  }
  return scratch.first(hull_size);
}

EnvelopeLine fit_lower_envelope(std::span<const EnvelopePoint> points, double anchor_x, double max_slope,
                                double preferred_slope, std::span<EnvelopePoint> hull_scratch) {
  assert(!points.empty());
  const std::span<const EnvelopePoint> hull = lower_hull(points, hull_scratch);

  // The slopes that make a supporting line at anchor_x: one edge's slope inside an edge,
  // the interval between two edges' slopes on a vertex, anything beyond the ends.
  double lowest_slope = -std::numeric_limits<double>::infinity();
  double highest_slope = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < hull.size(); ++i) {
    if (hull[i + 1].x <= anchor_x) {
      lowest_slope = edge_slope(hull[i], hull[i + 1]);
      continue;
    }
    if (hull[i].x >= anchor_x) {
      highest_slope = edge_slope(hull[i], hull[i + 1]);
      break;
    }
    lowest_slope = highest_slope = edge_slope(hull[i], hull[i + 1]);
    break;
  }
  double slope = std::clamp(preferred_slope, lowest_slope, highest_slope);
  slope = std::clamp(slope, -max_slope, max_slope);

  // For a fixed slope the highest line under all points touches the hull at its lowest
  // vertex in that direction; the minimum over hull vertices equals the one over all points.
  double height = std::numeric_limits<double>::infinity();
  for (const EnvelopePoint& v : hull) {
    height = std::min(height, v.y - slope * (v.x - anchor_x));
  }
  return {height, slope};
}

EnvelopeLine posterior_mean_line(std::span<const EnvelopePoint> hull, double mean_x, double sample_count,
                                 double excess_scale, double max_slope) {
  assert(!hull.empty() && excess_scale > 0.0 && sample_count >= 1.0);
  // g(b) = min over vertices of (y_v - b (x_v - mean_x)) is concave and piecewise linear: vertex
  // j is the minimiser for b between the slopes of its two edges (clamped to the prior range).
  const auto piece_low = [&](std::size_t j) {
    return j == 0 ? -max_slope : std::clamp(edge_slope(hull[j - 1], hull[j]), -max_slope, max_slope);
  };
  const auto piece_high = [&](std::size_t j) {
    return j + 1 == hull.size() ? max_slope : std::clamp(edge_slope(hull[j], hull[j + 1]), -max_slope, max_slope);
  };
  double g_max = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < hull.size(); ++j) {
    const double lo = piece_low(j);
    const double hi = piece_high(j);
    if (!(hi > lo)) continue;
    const double d = hull[j].x - mean_x;
    g_max = std::max({g_max, hull[j].y - lo * d, hull[j].y - hi * d});
  }
  // The LP line (the posterior mode): where every piece is clamped away (the slope sits on a
  // prior bound) and as a guard should the integrals ever fail to be finite.
  const auto mode = [&] {
    const double slope = hull.size() < 2 ? 0.0
                                         : std::clamp(edge_slope(hull.front(), hull.back()), -max_slope, max_slope);
    double height = std::numeric_limits<double>::infinity();
    for (const EnvelopePoint& v : hull) height = std::min(height, v.y - slope * (v.x - mean_x));
    // Its uncertainty as the prior's: the slope anywhere in +/-max_slope, the height one
    // excess scale per sample (no honest smaller figure exists here).
    EnvelopeLine line{height, slope};
    line.slope_variance = max_slope * max_slope / 3.0;
    line.height_variance = (excess_scale / sample_count) * (excess_scale / sample_count);
    return line;
  };
  if (!std::isfinite(g_max)) return mode();
  // Marginal posterior of b is proportional to exp(N g(b) / scale); integrate it piecewise in
  // closed form (exponents taken relative to the maximum so nothing overflows).
  const double rate = sample_count / excess_scale;
  double mass = 0.0;
  double first_moment = 0.0;          // integral of b * density
  double second_moment = 0.0;         // integral of b^2 * density
  double height_moment = 0.0;         // integral of g(b) * density
  double height_square_moment = 0.0;  // integral of g(b)^2 * density
  double height_slope_moment = 0.0;   // integral of g(b) b * density
  for (std::size_t j = 0; j < hull.size(); ++j) {
    const double lo = piece_low(j);
    const double hi = piece_high(j);
    if (!(hi > lo)) continue;
    const double d = hull[j].x - mean_x;
    const double k = -rate * d;  // exponent's slope in b
    const double c = rate * (hull[j].y - g_max);
    // Integrate from the piece's higher end, where the density peaks: the mass is
    // exp(peak) w (1 - e^-tau) / tau and the mean distance from that end w (1/tau - 1/(e^tau - 1)),
    // tau = |k| w; both forms stay exact from tau -> 0 (flat) to tau -> infinity (a spike),
    // and the piece's mean slope cannot leave [lo, hi].
    const double e_lo = c + k * lo;
    const double e_hi = c + k * hi;
    const bool peak_at_lo = e_lo >= e_hi;
    const double w = hi - lo;
    const double tau = std::abs(k) * w;
    const double spread = tau < 1e-12 ? 1.0 : -std::expm1(-tau) / tau;
    const double i0 = std::exp(peak_at_lo ? e_lo : e_hi) * w * spread;
    const double mean_offset = w * (tau < 1e-4 ? 0.5 - tau / 12.0 : 1.0 / tau - 1.0 / std::expm1(tau));
    // The second moment of the distance from the peak end, w^2 E[t^2] with t on [0, 1] of
    // density ~ exp(-tau t): 1/3 when flat, 2/tau^2 for a spike.
    const double mean_square_offset =
        w * w * (tau < 1e-3 ? 1.0 / 3.0 - tau / 12.0 : 2.0 / (tau * tau) - (1.0 + 2.0 / tau) / std::expm1(tau));
    const double peak = peak_at_lo ? lo : hi;
    const double sign = peak_at_lo ? 1.0 : -1.0;
    const double mean_slope = peak + sign * mean_offset;
    const double mean_square_slope = peak * peak + 2.0 * peak * sign * mean_offset + mean_square_offset;
    const double i1 = i0 * mean_slope;
    const double i2 = i0 * mean_square_slope;
    // On this piece g(b) = y_j - d b, so its moments follow from b's.
    mass += i0;
    first_moment += i1;
    second_moment += i2;
    height_moment += hull[j].y * i0 - d * i1;
    height_square_moment += hull[j].y * hull[j].y * i0 - 2.0 * hull[j].y * d * i1 + d * d * i2;
    height_slope_moment += hull[j].y * i1 - d * i2;
  }
  // Given b, the height's posterior is the envelope less an exponential of mean scale / N
  // (whose variance is (scale / N)^2, independent of b).
  EnvelopeLine line{height_moment / mass - excess_scale / sample_count, first_moment / mass};
  if (!(mass > 0.0) || !std::isfinite(line.height) || !std::isfinite(line.slope)) return mode();
  const double mean_g = height_moment / mass;
  const double excess_sd = excess_scale / sample_count;
  line.slope_variance = std::max(0.0, second_moment / mass - line.slope * line.slope);
  line.height_variance = std::max(0.0, height_square_moment / mass - mean_g * mean_g) + excess_sd * excess_sd;
  line.height_slope_covariance = height_slope_moment / mass - mean_g * line.slope;
  if (!std::isfinite(line.slope_variance) || !std::isfinite(line.height_variance) ||
      !std::isfinite(line.height_slope_covariance)) {
    line.slope_variance = line.height_variance = line.height_slope_covariance = 0.0;
  }
  return line;
}

}  // namespace rimu::drivers::alignment
