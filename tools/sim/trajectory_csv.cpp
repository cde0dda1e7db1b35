#include "tools/sim/trajectory_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "tools/sim/scenario_error.hpp"
#include "tools/sim/trajectory_shaping.hpp"

namespace rimu::sim {
namespace {

constexpr int kColumns = 4;
constexpr const char* kColumnNames[kColumns] = {"time_s", "fx_mps2", "fy_mps2", "fz_mps2"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool parse_double(std::string_view text, double& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && std::isfinite(out);
}

}  // namespace

std::vector<TrajectoryPoint> read_trajectory_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioUnreadable(path + ": cannot open the trajectory CSV");
  std::vector<TrajectoryPoint> points;
  std::string line;
  int line_number = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    std::string_view fields[kColumns];
    int count = 0;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = text.find(',', start);
      const std::string_view field = trim(text.substr(start, comma == std::string_view::npos ? comma : comma - start));
      if (count < kColumns) fields[count] = field;
      ++count;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    TrajectoryPoint p;
    double values[kColumns] = {};
    int bad_column = -1;
    for (int c = 0; c < kColumns && c < count; ++c) {
      if (!parse_double(fields[c], values[c])) {
        bad_column = c;
        break;
      }
    }
    // The first row that is text in its first field is taken as the header, once.
    if (header_allowed && bad_column == 0) {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    if (count != kColumns) {
      throw ScenarioError(path, line_number, "",
                          std::to_string(count) + " fields; a row is time_s, fx_mps2, fy_mps2, fz_mps2");
    }
    if (bad_column >= 0) {
      throw ScenarioError(path, line_number,
                          "column " + std::to_string(bad_column + 1) + " (" + kColumnNames[bad_column] + ")",
                          "'" + std::string(fields[bad_column]) + "' is not a finite number");
    }
    p.time_s = values[0];
    p.specific_force_mps2 = {values[1], values[2], values[3]};
    if (!points.empty() && !(p.time_s > points.back().time_s)) {
      throw ScenarioError(path, line_number, "column 1 (time_s)",
                          "time " + std::string(fields[0]) + " does not increase (the row before is at " +
                              std::to_string(points.back().time_s) + " s)");
    }
    points.push_back(p);
  }
  if (in.bad()) throw ScenarioUnreadable(path + ": read error");
  if (points.size() < 2) {
    throw ScenarioError(path, line_number, "",
                        "a trajectory needs at least two rows, found " + std::to_string(points.size()));
  }
  return points;
}

std::array<double, 3> TrajectoryCursor::at(double t_s) {
  const auto& p = *points_;
  const bool looped = loop_period_s_ > 0.0;
  if (looped) {
    t_s = p.front().time_s + std::fmod(t_s - p.front().time_s, loop_period_s_);
    if (t_s < p.front().time_s) t_s += loop_period_s_;
  }
  if (t_s <= p.front().time_s) return p.front().specific_force_mps2;
  if (t_s >= p.back().time_s) return p.back().specific_force_mps2;
  if (p[index_].time_s > t_s) {
    // A caller that went back in time, or a loop that wrapped: search instead of walking back.
    const auto after =
        std::upper_bound(p.begin(), p.end(), t_s, [](double t, const TrajectoryPoint& q) { return t < q.time_s; });
    index_ = static_cast<std::size_t>(after - p.begin()) - 1;
  }
  while (index_ + 1 < p.size() && p[index_ + 1].time_s <= t_s) ++index_;
  if (interpolation_ == TrajectoryInterpolation::cubic) return cubic_hermite_at(p, index_, t_s, looped);
  const TrajectoryPoint& a = p[index_];
  const TrajectoryPoint& b = p[index_ + 1];
  const double w = (t_s - a.time_s) / (b.time_s - a.time_s);
  std::array<double, 3> f{};
  for (std::size_t i = 0; i < 3; ++i) {
    f[i] = a.specific_force_mps2[i] + w * (b.specific_force_mps2[i] - a.specific_force_mps2[i]);
  }
  return f;
}

}  // namespace rimu::sim
