#pragma once
// The aligner's refusal of a configuration, with the setting it is about as a type, so that a
// caller can point at that setting (the daemon's loader names its TOML key and line) without
// reading the message, which is for people.

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rimu::drivers::alignment {

// The AlignerConfig field a ConfigurationError is about.
enum class Setting : std::uint8_t {
  node_count,
  sample_rate_hz,
  epoch_rate_hz,
  latency_budget_ns,  // negative, or more than half the per-node history at sample_rate_hz
  stale_after_periods,
  max_backlog_ns,  // below latency_budget_ns
  clock_min_receive_latency_ns,
  clock_bin_us,
  clock_prior_latency_scale_ns,
  clock_window_bins,
  clock_max_drift_ppm,
  clock_settle_us,
  clock_step_back_ns,
  clock_step_forward_ns,
};

// Every Setting, in declaration order: for callers (and tests) that must cover each one.
inline constexpr std::array kAllSettings = {
    Setting::node_count,
    Setting::sample_rate_hz,
    Setting::epoch_rate_hz,
    Setting::latency_budget_ns,
    Setting::stale_after_periods,
    Setting::max_backlog_ns,
    Setting::clock_min_receive_latency_ns,
    Setting::clock_bin_us,
    Setting::clock_prior_latency_scale_ns,
    Setting::clock_window_bins,
    Setting::clock_max_drift_ppm,
    Setting::clock_settle_us,
    Setting::clock_step_back_ns,
    Setting::clock_step_forward_ns,
};
static_assert(
    [] {
      for (std::size_t i = 0; i < kAllSettings.size(); ++i) {
        if (static_cast<std::size_t>(kAllSettings[i]) != i) return false;
      }
      return static_cast<std::size_t>(Setting::clock_step_forward_ns) + 1 == kAllSettings.size();
    }(),
    "kAllSettings lists every Setting once, in order: add a new one here too");

// A configuration the EpochAligner cannot run on (see find_config_error). Still a
// std::invalid_argument, which is what callers caught before the setting was typed.
class ConfigurationError : public std::invalid_argument {
 public:
  ConfigurationError(Setting setting, const std::string& what) : std::invalid_argument(what), setting_(setting) {}
  Setting setting() const { return setting_; }

 private:
  Setting setting_;
};

}  // namespace rimu::drivers::alignment
