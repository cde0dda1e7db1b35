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

// Linear interpolation between the rows around t. Each caller keeps its own cursor, which only
// moves forward as its times increase, so a whole run costs O(rows + samples).
class TrajectoryCursor {
 public:
  explicit TrajectoryCursor(const std::vector<TrajectoryPoint>* points) : points_(points) {}
  std::array<double, 3> at(double t_s);

 private:
  const std::vector<TrajectoryPoint>* points_;
  std::size_t index_ = 0;  // points_[index_].time_s <= t < points_[index_ + 1].time_s, clamped
};

}  // namespace rimu::sim
