#include "tools/sim/motion_model.hpp"

#include <cmath>
#include <numbers>

namespace rimu::sim {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

}  // namespace

std::array<double, 3> gravity_reaction_mps2(double roll_deg, double pitch_deg, double gravity_mps2) {
  const double roll = roll_deg * kRadPerDeg;
  const double pitch = pitch_deg * kRadPerDeg;
  return {-gravity_mps2 * std::sin(pitch), gravity_mps2 * std::sin(roll) * std::cos(pitch),
          gravity_mps2 * std::cos(roll) * std::cos(pitch)};
}

AxisProjection::AxisProjection(const MotionSpec& motion, const std::array<double, 3>& axis)
    : kind_(motion.kind), axis_(axis), cursor_(&motion.trajectory, motion.interpolation, motion.loop_period_s) {
  if (kind_ == MotionKind::trajectory) return;
  const std::array<double, 3> g = gravity_reaction_mps2(motion.roll_deg, motion.pitch_deg, motion.gravity_mps2);
  constant_mps2_ = axis[0] * g[0] + axis[1] * g[1] + axis[2] * g[2];
  if (kind_ == MotionKind::sinusoids) {
    for (const Sinusoid& s : motion.sinusoids) {
      const double projected = s.amplitude_mps2 * axis[static_cast<std::size_t>(s.axis)];
      if (projected == 0.0) continue;
      sines_.push_back({projected, 2.0 * std::numbers::pi * s.frequency_hz, s.phase_deg * kRadPerDeg});
    }
  }
}

double AxisProjection::specific_force_mps2(double t_s) {
  switch (kind_) {
    case MotionKind::static_attitude: return constant_mps2_;
    case MotionKind::sinusoids: {
      double f = constant_mps2_;
      for (const ProjectedSine& s : sines_)
        f += s.amplitude_mps2 * std::sin(s.angular_rate_rad_per_s * t_s + s.phase_rad);
      return f;
    }
    case MotionKind::trajectory: {
      const std::array<double, 3> f = cursor_.at(t_s);
      return axis_[0] * f[0] + axis_[1] * f[1] + axis_[2] * f[2];
    }
  }
  return constant_mps2_;
}

}  // namespace rimu::sim
