#pragma once
// One node's accelerometer: the projection of the specific force on its axis, its bias and
// bias random walk, white noise, its faults, then what the node can send: quantised to the
// 1e-6 m/s^2 LSB, clamped at its range (with the saturated flag), flags, INT32_MIN.

#include <cstdint>

#include "tools/sim/motion_model.hpp"
#include "tools/sim/node_faults.hpp"
#include "tools/sim/node_parameters.hpp"
#include "tools/sim/random_stream.hpp"

namespace rimu::sim {

struct SensorReading {
  bool transmitted = true;  // false while the node is silent (dropout)
  bool has_value = true;    // false: INT32_MIN
  std::int32_t raw = 0;     // LSB of 1e-6 m/s^2
  std::uint8_t status = 0;  // drivers::NodeStatusFlag bits
  // How far this output is from a healthy node's (axis projection plus white noise), in
  // nominal sigmas: the offset from bias, walk and faults, and the excess of a noise fault,
  // combined as independent errors. The truth's expected health is derived from it.
  double deviation_sigmas = 0.0;
};

class SensorChannel {
 public:
  SensorChannel(const NodeParameters& node, const MotionSpec& motion, NodeFaults faults, std::uint64_t seed);

  // Readings must be asked for in increasing time (the bias walk integrates between them).
  SensorReading read(double t_s);

  const NodeFaults& faults() const { return faults_; }

 private:
  AxisProjection projection_;
  NodeFaults faults_;
  RandomStream rng_;
  double sigma_mps2_;
  double bias_mps2_;
  double walk_density_;
  double range_mps2_;
  double walk_mps2_ = 0.0;
  double last_time_s_ = 0.0;
  std::int32_t last_raw_ = 0;
  std::uint8_t last_saturated_ = 0;
  bool has_last_ = false;
};

}  // namespace rimu::sim
