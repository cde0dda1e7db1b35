#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rimu::fdi {

// The setting a ConfigurationError is about, so that a caller can point at it (the daemon's
// loader names its TOML key and line) without reading the message, which is for people.
enum class Setting : std::uint8_t {
  sensor_axes,              // Geometry: sensor count, cone half-angle, an axis, their rank
  sensor_sigmas,            // NoiseModel: a sigma, their count, or a count unlike the geometry's
  parity_groups,            // some group EPSA needs of the (whitened) axes does not span 3-D
  false_alarm_probability,  // EpsaSettings
  dsd_threshold_sigma,      // EpsaSettings: T2
  persistence_n,            // HealthEngineSettings
  persistence_k,
  flat_line_epochs,
  bias_time_constant_epochs,
  bias_limit_mps2,
  sequential_false_detection_per_epoch,  // SequentialSettings
  sequential_consistency_probability,
  sequential_decision_margin,
  sequential_pair_penalty,
};

// Every Setting, in declaration order: for callers (and tests) that must cover each one.
inline constexpr std::array kAllSettings = {
    Setting::sensor_axes,
    Setting::sensor_sigmas,
    Setting::parity_groups,
    Setting::false_alarm_probability,
    Setting::dsd_threshold_sigma,
    Setting::persistence_n,
    Setting::persistence_k,
    Setting::flat_line_epochs,
    Setting::bias_time_constant_epochs,
    Setting::bias_limit_mps2,
    Setting::sequential_false_detection_per_epoch,
    Setting::sequential_consistency_probability,
    Setting::sequential_decision_margin,
    Setting::sequential_pair_penalty,
};
static_assert(
    [] {
      for (std::size_t i = 0; i < kAllSettings.size(); ++i) {
        if (static_cast<std::size_t>(kAllSettings[i]) != i) return false;
      }
      return static_cast<std::size_t>(Setting::sequential_pair_penalty) + 1 == kAllSettings.size();
    }(),
    "kAllSettings lists every Setting once, in order: add a new one here too");

// Thrown at construction only (geometry, noise model, thresholds): a configuration the
// method cannot run on. The message names the offending sensor, value or property; setting()
// names which input it is about.
class ConfigurationError : public std::invalid_argument {
 public:
  ConfigurationError(Setting setting, const std::string& what) : std::invalid_argument(what), setting_(setting) {}
  Setting setting() const { return setting_; }

 private:
  Setting setting_;
};

}  // namespace rimu::fdi
