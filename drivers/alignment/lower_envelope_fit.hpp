#pragma once
// The line that lies under every point and is as high as possible at one anchor abscissa:
// the linear program of Moon, Skelly and Towsley ("Estimation and removal of clock skew from
// network delay measurements", INFOCOM 1999) for delays that are never below the true line.
// Its optimum is the lower convex hull's edge that spans the anchor, so it is found by one
// monotone-chain pass. Pure: no allocation, the caller lends the scratch space.

#include <span>

namespace rimu::drivers::alignment {

struct EnvelopePoint {
  double x = 0.0;
  double y = 0.0;
};

// y(x) = height + slope * (x - anchor_x)
struct EnvelopeLine {
  double height = 0.0;
  double slope = 0.0;
  // posterior_mean_line only (0 elsewhere): the posterior variances of the slope and of the
  // height at the anchor, and their covariance, so that the line's standard uncertainty at
  // any x is sqrt(height_variance + 2 cov (x - anchor) + slope_variance (x - anchor)^2).
  double slope_variance = 0.0;
  double height_variance = 0.0;
  double height_slope_covariance = 0.0;
};

// `points` sorted by strictly increasing x, at least one; `hull_scratch` at least as long.
// The slope is kept within +/-max_slope (a physical bound on drift that tames the first
// seconds, when two close points could imply any slope). Where the optimum is not unique
// (anchor on a hull vertex, or a single point) the slope nearest `preferred_slope` is taken.
EnvelopeLine fit_lower_envelope(std::span<const EnvelopePoint> points, double anchor_x, double max_slope,
                                double preferred_slope, std::span<EnvelopePoint> hull_scratch);

// The lower convex hull of `points` (sorted by strictly increasing x), written into `scratch`.
std::span<const EnvelopePoint> lower_hull(std::span<const EnvelopePoint> points, std::span<EnvelopePoint> scratch);

// The posterior-mean line when the excesses above the true line are exponential with mean
// `excess_scale` (for excesses that are flat on [0, R], scale R gives the same density at
// zero, which is all that matters for the lowest points) and the slope is a priori flat on
// +/-max_slope. `hull` is the lower hull of `sample_count` points whose mean abscissa is
// `mean_x`; the line is returned anchored at mean_x.
//
// Why: the LP optimum is the posterior mode, and its slope is decided by the two hull vertices
// that happen to straddle the anchor, so extrapolating it to the newest sample (where the
// estimate is needed) carries that slope error over half the window. The posterior mean
// integrates over every slope the hull allows, weighted exp(N g(b) / scale) where g(b) is the
// highest line of slope b under the points; on the simulated nodes it cuts the rms error at
// the newest sample by about a third (docs/alignment.md).
EnvelopeLine posterior_mean_line(std::span<const EnvelopePoint> hull, double mean_x, double sample_count,
                                 double excess_scale, double max_slope);

}  // namespace rimu::drivers::alignment
