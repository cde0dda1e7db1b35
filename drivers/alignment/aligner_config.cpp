#include "drivers/alignment/aligner_config.hpp"

#include <cmath>
#include <sstream>

namespace rimu::drivers::alignment {
namespace {

template <typename... Parts>
ConfigurationError refusal(Setting setting, const Parts&... parts) {
  std::ostringstream text;
  text << "alignment: ";
  (text << ... << parts);
  return ConfigurationError(setting, text.str());
}

}  // namespace

std::optional<ConfigurationError> find_config_error(const AlignerConfig& c) {
  const auto bad_rate = [](double hz) { return !(hz >= 1.0 && hz <= kMaxSampleRate_hz); };
  if (c.node_count < 1 || c.node_count > kMaxNodes) {
    return refusal(Setting::node_count, "node_count ", c.node_count, " is outside 1..", kMaxNodes);
  }
  if (bad_rate(c.sample_rate_hz)) {
    return refusal(Setting::sample_rate_hz, "sample_rate_hz ", c.sample_rate_hz, " is outside 1..", kMaxSampleRate_hz);
  }
  if (bad_rate(c.epoch_rate_hz)) {
    return refusal(Setting::epoch_rate_hz, "epoch_rate_hz ", c.epoch_rate_hz, " is outside 1..", kMaxSampleRate_hz);
  }
  if (c.latency_budget_ns < 0) {
    return refusal(Setting::latency_budget_ns, "latency_budget_ns ", c.latency_budget_ns, " is negative");
  }
  if (static_cast<double>(c.latency_budget_ns) * 1e-9 * c.sample_rate_hz >
      static_cast<double>(kSampleHistoryCapacity) / 2.0) {
    return refusal(Setting::latency_budget_ns, "latency_budget_ns ", c.latency_budget_ns, " spans more than ",
                   kSampleHistoryCapacity / 2, " samples at ", c.sample_rate_hz, " Hz (the per-node history holds ",
                   kSampleHistoryCapacity, ")");
  }
  if (c.stale_after_periods < 1) {
    return refusal(Setting::stale_after_periods, "stale_after_periods ", c.stale_after_periods, " must be at least 1");
  }
  if (c.max_backlog_ns < c.latency_budget_ns) {
    return refusal(Setting::max_backlog_ns, "max_backlog_ns ", c.max_backlog_ns, " is below latency_budget_ns ",
                   c.latency_budget_ns);
  }
  if (c.clock.min_receive_latency_ns < 0) {
    return refusal(Setting::clock_min_receive_latency_ns, "clock.min_receive_latency_ns ",
                   c.clock.min_receive_latency_ns, " is negative");
  }
  if (c.clock.bin_us < 1000) {
    return refusal(Setting::clock_bin_us, "clock.bin_us ", c.clock.bin_us, " is below 1000");
  }
  if (!(c.clock.prior_latency_scale_ns > 0.0)) {
    return refusal(Setting::clock_prior_latency_scale_ns, "clock.prior_latency_scale_ns ",
                   c.clock.prior_latency_scale_ns, " must be positive");
  }
  if (c.clock.window_bins < 2 || c.clock.window_bins > static_cast<int>(kMaxClockBins)) {
    return refusal(Setting::clock_window_bins, "clock.window_bins ", c.clock.window_bins, " is outside 2..",
                   kMaxClockBins);
  }
  if (!(c.clock.max_drift_ppm > 0.0 && c.clock.max_drift_ppm < 10'000.0)) {
    return refusal(Setting::clock_max_drift_ppm, "clock.max_drift_ppm ", c.clock.max_drift_ppm,
                   " is outside (0, 10000)");
  }
  if (c.clock.settle_us < 0) {
    return refusal(Setting::clock_settle_us, "clock.settle_us ", c.clock.settle_us, " is negative");
  }
  // One sentence for the pair (as before the setting was typed); the setting is the one at fault.
  if (c.clock.step_back_ns <= 0 || c.clock.step_forward_ns <= 0) {
    return refusal(c.clock.step_back_ns <= 0 ? Setting::clock_step_back_ns : Setting::clock_step_forward_ns,
                   "clock.step_back_ns and clock.step_forward_ns must be positive");
  }
  return std::nullopt;
}

std::string describe_config_error(const AlignerConfig& config) {
  const std::optional<ConfigurationError> error = find_config_error(config);
  return error ? std::string(error->what()) : std::string();
}

}  // namespace rimu::drivers::alignment
