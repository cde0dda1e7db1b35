#include "tools/sim/sensor_channel.hpp"

#include <cmath>

#include "drivers/node_sample.hpp"
#include "drivers/transport/sample_codec.hpp"

namespace rimu::sim {

SensorChannel::SensorChannel(const NodeParameters& node, const MotionSpec& motion, NodeFaults faults,
                             std::uint64_t seed)
    : projection_(motion, node.axis),
      faults_(std::move(faults)),
      rng_(seed, RandomPurpose::node_sensor, static_cast<std::uint64_t>(node.node)),
      sigma_mps2_(node.sensor.sigma_mps2),
      bias_mps2_(node.sensor.bias_mps2),
      walk_density_(node.sensor.bias_walk_mps2_per_sqrt_s),
      range_mps2_(node.sensor.range_mps2) {}

SensorReading SensorChannel::read(double t_s) {
  const FaultEffect effect = faults_.empty() ? FaultEffect{} : faults_.at(t_s);
  if (walk_density_ > 0.0 && has_last_) {
    walk_mps2_ += walk_density_ * std::sqrt(t_s - last_time_s_) * rng_.normal();
  }
  last_time_s_ = t_s;

  const double truth_mps2 = projection_.specific_force_mps2(t_s);
  // The noise is drawn whatever the faults say, so a fault changes no later draw.
  const double noise_mps2 = sigma_mps2_ * rng_.normal();
  const double offset_mps2 = bias_mps2_ + walk_mps2_ + effect.offset_mps2;

  SensorReading r;
  r.transmitted = !effect.silent;
  std::uint8_t saturated = 0;
  if (effect.stuck && has_last_) {
    r.raw = last_raw_;
    saturated = last_saturated_;
  } else {
    double value = truth_mps2 + offset_mps2 + noise_mps2 * effect.noise_factor;
    if (value > range_mps2_) {
      value = range_mps2_;
      saturated = drivers::kNodeSaturated;
    } else if (value < -range_mps2_) {
      value = -range_mps2_;
      saturated = drivers::kNodeSaturated;
    }
    r.raw = static_cast<std::int32_t>(std::lround(value / drivers::kSampleLsb_mps2));
    last_raw_ = r.raw;
    last_saturated_ = saturated;
    has_last_ = true;
  }
  r.status = static_cast<std::uint8_t>(saturated | effect.flags);
  r.has_value = !effect.no_measurement;

  const double offset_sigmas = effect.stuck
                                   ? (static_cast<double>(r.raw) * drivers::kSampleLsb_mps2 - truth_mps2) / sigma_mps2_
                                   : offset_mps2 / sigma_mps2_;
  const double excess_noise_sigmas =
      effect.noise_factor > 1.0 ? std::sqrt(effect.noise_factor * effect.noise_factor - 1.0) : 0.0;
  r.deviation_sigmas = std::hypot(offset_sigmas, excess_noise_sigmas);
  return r;
}

}  // namespace rimu::sim
