#pragma once
// The specific force the RIMU body feels, and its projection on one node's sensitive axis
// (protocol.md: m_k = h_k . f + b_k + noise).

#include <array>
#include <vector>

#include "tools/sim/scenario.hpp"
#include "tools/sim/trajectory_csv.hpp"

namespace rimu::sim {

// Gravity's reaction in the body frame for ZYX Euler angles, in a level frame with z up:
// f = g [-sin(pitch), sin(roll) cos(pitch), cos(roll) cos(pitch)]; yaw does not enter.
std::array<double, 3> gravity_reaction_mps2(double roll_deg, double pitch_deg, double gravity_mps2);

// h . f(t) for one node, with the per-node work done once: a static motion is one constant,
// sinusoids are pre-projected, a trajectory keeps its own forward-moving cursor.
class AxisProjection {
 public:
  AxisProjection(const MotionSpec& motion, const std::array<double, 3>& axis);

  double specific_force_mps2(double t_s);

 private:
  struct ProjectedSine {
    double amplitude_mps2;  // A * h[axis]
    double angular_rate_rad_per_s;
    double phase_rad;
  };

  MotionKind kind_;
  double constant_mps2_ = 0.0;
  std::vector<ProjectedSine> sines_;
  std::array<double, 3> axis_{};
  TrajectoryCursor cursor_;
};

}  // namespace rimu::sim
