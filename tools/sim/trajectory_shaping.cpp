#include "tools/sim/trajectory_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rimu::sim {
namespace {

using Vec3 = std::array<double, 3>;

// The slope of the rows at row i (per second), from its two neighbours; at an open end, from
// the one it has.
Vec3 tangent_at(const std::vector<TrajectoryPoint>& rows, std::size_t i, bool periodic) {
  const std::size_t last = rows.size() - 1;
  std::size_t before = i == 0 ? 0 : i - 1;
  std::size_t after = i == last ? last : i + 1;
  double span = rows[after].time_s - rows[before].time_s;
  if (periodic && (i == 0 || i == last)) {
    // rows[last] is rows[0] one period later: its neighbours are rows[last - 1] and rows[1].
    before = last - 1;
    after = 1;
    span = (rows[1].time_s - rows[0].time_s) + (rows[last].time_s - rows[last - 1].time_s);
  }
  Vec3 slope{};
  for (std::size_t c = 0; c < 3; ++c) {
    slope[c] = (rows[after].specific_force_mps2[c] - rows[before].specific_force_mps2[c]) / span;
  }
  return slope;
}

// A 2nd-order Butterworth low-pass by the bilinear transform, prewarped so that its -3 dB point
// is exactly at the cut-off; transposed direct form II, one state pair per axis.
class Butterworth2 {
 public:
  Butterworth2(double cutoff_hz, double sample_rate_hz) {
    const double k = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
    const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
    b0_ = k * k * norm;
    b1_ = 2.0 * b0_;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
  }

  // The state of a filter that has seen x for ever (unity gain at DC).
  void settle_at(const Vec3& x) {
    for (std::size_t c = 0; c < 3; ++c) {
      z1_[c] = (1.0 - b0_) * x[c];
      z2_[c] = (b0_ - a2_) * x[c];
    }
  }

  Vec3 step(const Vec3& x) {
    Vec3 y{};
    for (std::size_t c = 0; c < 3; ++c) {
      y[c] = b0_ * x[c] + z1_[c];
      z1_[c] = b1_ * x[c] - a1_ * y[c] + z2_[c];
      z2_[c] = b0_ * x[c] - a2_ * y[c];
    }
    return y;
  }

 private:
  double b0_ = 0.0, b1_ = 0.0, a1_ = 0.0, a2_ = 0.0;
  Vec3 z1_{}, z2_{};
};

}  // namespace

void map_trajectory_axes(std::vector<TrajectoryPoint>& rows, const std::array<AxisSource, 3>& axes) {
  for (TrajectoryPoint& p : rows) {
    const Vec3 csv = p.specific_force_mps2;
    for (std::size_t i = 0; i < 3; ++i) {
      p.specific_force_mps2[i] = axes[i].sign * csv[static_cast<std::size_t>(axes[i].column)];
    }
  }
}

double close_trajectory_loop(std::vector<TrajectoryPoint>& rows, double gap_s) {
  TrajectoryPoint again = rows.front();
  again.time_s = rows.back().time_s + gap_s;
  rows.push_back(again);
  return again.time_s - rows.front().time_s;
}

Vec3 cubic_hermite_at(const std::vector<TrajectoryPoint>& rows, std::size_t i, double t_s, bool periodic) {
  const TrajectoryPoint& a = rows[i];
  const TrajectoryPoint& b = rows[i + 1];
  const double h = b.time_s - a.time_s;
  const double u = (t_s - a.time_s) / h;
  const double u2 = u * u;
  const double u3 = u2 * u;
  const double h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
  const double h10 = u3 - 2.0 * u2 + u;
  const double h01 = -2.0 * u3 + 3.0 * u2;
  const double h11 = u3 - u2;
  const Vec3 ma = tangent_at(rows, i, periodic);
  const Vec3 mb = tangent_at(rows, i + 1, periodic);
  Vec3 f{};
  for (std::size_t c = 0; c < 3; ++c) {
    f[c] = h00 * a.specific_force_mps2[c] + h10 * h * ma[c] + h01 * b.specific_force_mps2[c] + h11 * h * mb[c];
  }
  return f;
}

std::vector<TrajectoryPoint> output_filtered_trajectory(const std::vector<TrajectoryPoint>& rows, double bandwidth_hz,
                                                        bool periodic) {
  const double t0 = rows.front().time_s;
  const double length_s = rows.back().time_s - t0;
  const auto intervals = static_cast<std::size_t>(std::max(1.0, std::round(length_s * kFilterGrid_hz)));
  const double spacing_s = length_s / static_cast<double>(intervals);
  // The loop's grid stops one spacing short of the period: its end is its start again.
  const std::size_t count = periodic ? intervals : intervals + 1;
  std::vector<TrajectoryPoint> grid(count);
  std::size_t segment = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const double t = j == intervals ? rows.back().time_s : t0 + static_cast<double>(j) * spacing_s;
    while (segment + 2 < rows.size() && rows[segment + 1].time_s <= t) ++segment;
    grid[j] = {t, cubic_hermite_at(rows, segment, t, periodic)};
  }
  Butterworth2 filter(bandwidth_hz, 1.0 / spacing_s);
  filter.settle_at(grid.front().specific_force_mps2);
  if (periodic) {
    for (const TrajectoryPoint& p : grid) filter.step(p.specific_force_mps2);
  }
  for (TrajectoryPoint& p : grid) p.specific_force_mps2 = filter.step(p.specific_force_mps2);
  if (periodic) grid.push_back({rows.back().time_s, grid.front().specific_force_mps2});
  return grid;
}

}  // namespace rimu::sim
