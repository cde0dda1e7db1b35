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

double edge_slope(const EnvelopePoint& a, const EnvelopePoint& b) {
  return (b.y - a.y) / (b.x - a.x);
}

}  // namespace

std::span<const EnvelopePoint> lower_hull(std::span<const EnvelopePoint> points,
                                          std::span<EnvelopePoint> scratch) {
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

EnvelopeLine fit_lower_envelope(std::span<const EnvelopePoint> points, double anchor_x,
                                double max_slope, double preferred_slope,
                                std::span<EnvelopePoint> hull_scratch) {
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

EnvelopeLine posterior_mean_line(std::span<const EnvelopePoint> hull, double mean_x,
                                 double sample_count, double excess_scale, double max_slope) {
  assert(!hull.empty() && excess_scale > 0.0 && sample_count >= 1.0);
  // g(b) = min over vertices of (y_v - b (x_v - mean_x)) is concave and piecewise linear: vertex
  // j is the minimiser for b between the slopes of its two edges (clamped to the prior range).
  const auto piece_low = [&](std::size_t j) {
    return j == 0 ? -max_slope : std::clamp(edge_slope(hull[j - 1], hull[j]), -max_slope, max_slope);
  };
  const auto piece_high = [&](std::size_t j) {
    return j + 1 == hull.size() ? max_slope
                                : std::clamp(edge_slope(hull[j], hull[j + 1]), -max_slope, max_slope);
  };
  double g_max = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < hull.size(); ++j) {
    const double lo = piece_low(j);
    const double hi = piece_high(j);
    if (!(hi > lo)) continue;
    const double d = hull[j].x - mean_x;
    g_max = std::max({g_max, hull[j].y - lo * d, hull[j].y - hi * d});
  }
  if (!std::isfinite(g_max)) {  // every piece clamped away: the slope sits on a prior bound
    const double slope = std::clamp(edge_slope(hull.front(), hull.back()), -max_slope, max_slope);
    double height = std::numeric_limits<double>::infinity();
    for (const EnvelopePoint& v : hull) height = std::min(height, v.y - slope * (v.x - mean_x));
    return {height, slope};
  }
  // Marginal posterior of b is proportional to exp(N g(b) / scale); integrate it piecewise in
  // closed form (exponents taken relative to the maximum so nothing overflows).
  const double rate = sample_count / excess_scale;
  double mass = 0.0;
  double first_moment = 0.0;  // integral of b * density
  double height_moment = 0.0; // integral of g(b) * density
  for (std::size_t j = 0; j < hull.size(); ++j) {
    const double lo = piece_low(j);
    const double hi = piece_high(j);
    if (!(hi > lo)) continue;
    const double d = hull[j].x - mean_x;
    const double k = -rate * d;  // exponent's slope in b
    const double c = rate * (hull[j].y - g_max);
    const double e_lo = std::exp(c + k * lo);
    const double e_hi = std::exp(c + k * hi);
    double i0 = 0.0;
    double i1 = 0.0;
    if (std::abs(k * (hi - lo)) < 1e-9) {
      i0 = (hi - lo) * std::exp(c + k * 0.5 * (lo + hi));
      i1 = i0 * 0.5 * (lo + hi);
    } else {
      i0 = (e_hi - e_lo) / k;
      i1 = (hi * e_hi - lo * e_lo) / k - i0 / k;
    }
    mass += i0;
    first_moment += i1;
    height_moment += hull[j].y * i0 - d * i1;
  }
  // Given b, the height's posterior is the envelope less an exponential of mean scale / N.
  return {height_moment / mass - excess_scale / sample_count, first_moment / mass};
}

}  // namespace rimu::drivers::alignment
