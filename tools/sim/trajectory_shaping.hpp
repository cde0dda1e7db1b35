#pragma once
// What turns a recorded specific-force trajectory (a real flight's accelerometer log) into the
// signal a node's sensing element feeds its output filter, and the filter's output: the axes
// mapped into the RIMU's body frame, the flight repeated for long runs, a smooth interpolant
// between the recording's rows, and the output filter (docs/sim.md, "Real flights").

#include <array>
#include <cstddef>
#include <vector>

#include "tools/sim/scenario.hpp"

namespace rimu::sim {

// The uniform grid the output filter runs on: fine enough that the bilinear transform's
// frequency warping is negligible up to a node's 500 Hz Nyquist limit (1 kHz nodes) and the
// cubic read-back between grid points is far below the sensors' noise.
inline constexpr double kFilterGrid_hz = 8000.0;
// The highest bandwidth_hz the grid can represent honestly (a sixteenth of its rate).
inline constexpr double kMaxOutputBandwidth_hz = kFilterGrid_hz / 16.0;

// Body axis i becomes sign * CSV column axes[i].column, in place.
void map_trajectory_axes(std::vector<TrajectoryPoint>& rows, const std::array<AxisSource, 3>& axes);

// Appends the first row again gap_s after the last, so the trajectory is one period of a loop:
// [first.time_s, first.time_s + period). Returns the period.
double close_trajectory_loop(std::vector<TrajectoryPoint>& rows, double gap_s);

// The C1 cubic Hermite interpolant through the rows at t, in segment [rows[i], rows[i + 1]]
// (rows[i].time_s <= t <= rows[i + 1].time_s). Tangents are the centred differences of the
// neighbouring rows; periodic: the rows are one closed loop (the last row repeats the first).
std::array<double, 3> cubic_hermite_at(const std::vector<TrajectoryPoint>& rows, std::size_t i, double t_s,
                                       bool periodic);

// The 2nd-order Butterworth low-pass at bandwidth_hz (its -3 dB point) applied to the cubic
// interpolant of rows, sampled on the kFilterGrid_hz grid from rows.front().time_s to
// rows.back().time_s. Not periodic: the filter starts at rest on the first row (a vehicle
// standing still before take-off). Periodic: it is run through one period to forget its start,
// so the output is the loop's steady state and its last point equals its first.
std::vector<TrajectoryPoint> output_filtered_trajectory(const std::vector<TrajectoryPoint>& rows, double bandwidth_hz,
                                                        bool periodic);

}  // namespace rimu::sim
