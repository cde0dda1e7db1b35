#pragma once
// A specific-force trajectory from a CSV file: one row per instant, "time_s, fx, fy, fz"
// (m/s^2, body frame), an optional header row, '#' comments and blank lines allowed.

#include <string>
#include <vector>

#include "tools/sim/scenario.hpp"

namespace rimu::sim {

// Reads and checks the whole file: four numeric fields per row, times strictly increasing.
// Throws ScenarioError naming the file, the line and the column; ScenarioUnreadable when the
// file cannot be opened.
std::vector<TrajectoryPoint> read_trajectory_csv(const std::string& path);

// Interpolation between the rows around t (linear, or the cubic of trajectory_shaping.hpp).
// Each caller keeps its own cursor, which only moves forward as its times increase, so a whole
// run costs O(rows + samples). With a loop period the rows are one period (their last row
// repeats the first) and t wraps; without, t is clamped to the rows.
class TrajectoryCursor {
 public:
  explicit TrajectoryCursor(const std::vector<TrajectoryPoint>* points,
                            TrajectoryInterpolation interpolation = TrajectoryInterpolation::linear,
                            double loop_period_s = 0.0)
      : points_(points), interpolation_(interpolation), loop_period_s_(loop_period_s) {}
  std::array<double, 3> at(double t_s);

 private:
  const std::vector<TrajectoryPoint>* points_;
  TrajectoryInterpolation interpolation_;
  double loop_period_s_;
  std::size_t index_ = 0;  // points_[index_].time_s <= t < points_[index_ + 1].time_s, clamped
};

}  // namespace rimu::sim
