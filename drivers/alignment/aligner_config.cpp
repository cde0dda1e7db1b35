#include "drivers/alignment/aligner_config.hpp"

#include <cmath>
#include <sstream>

namespace rimu::drivers::alignment {

std::string describe_config_error(const AlignerConfig& c) {
  std::ostringstream err;
  const auto bad_rate = [](double hz) { return !(hz >= 1.0 && hz <= kMaxSampleRate_hz); };
  if (c.node_count < 1 || c.node_count > kMaxNodes) {
    err << "alignment: node_count " << c.node_count << " is outside 1.." << kMaxNodes;
  } else if (bad_rate(c.sample_rate_hz)) {
    err << "alignment: sample_rate_hz " << c.sample_rate_hz << " is outside 1.." << kMaxSampleRate_hz;
  } else if (bad_rate(c.epoch_rate_hz)) {
    err << "alignment: epoch_rate_hz " << c.epoch_rate_hz << " is outside 1.." << kMaxSampleRate_hz;
  } else if (c.latency_budget_ns < 0) {
    err << "alignment: latency_budget_ns " << c.latency_budget_ns << " is negative";
  } else if (static_cast<double>(c.latency_budget_ns) * 1e-9 * c.sample_rate_hz >
             static_cast<double>(kSampleHistoryCapacity) / 2.0) {
    err << "alignment: latency_budget_ns " << c.latency_budget_ns << " spans more than "
        << kSampleHistoryCapacity / 2 << " samples at " << c.sample_rate_hz
        << " Hz (the per-node history holds " << kSampleHistoryCapacity << ")";
  } else if (c.stale_after_periods < 1) {
    err << "alignment: stale_after_periods " << c.stale_after_periods << " must be at least 1";
  } else if (c.max_backlog_ns < c.latency_budget_ns) {
    err << "alignment: max_backlog_ns " << c.max_backlog_ns << " is below latency_budget_ns "
        << c.latency_budget_ns;
  } else if (c.clock.min_receive_latency_ns < 0) {
    err << "alignment: clock.min_receive_latency_ns " << c.clock.min_receive_latency_ns
        << " is negative";
  } else if (c.clock.bin_us < 1000) {
    err << "alignment: clock.bin_us " << c.clock.bin_us << " is below 1000";
  } else if (!(c.clock.prior_latency_scale_ns > 0.0)) {
    err << "alignment: clock.prior_latency_scale_ns " << c.clock.prior_latency_scale_ns
        << " must be positive";
  } else if (c.clock.window_bins < 2 || c.clock.window_bins > static_cast<int>(kMaxClockBins)) {
    err << "alignment: clock.window_bins " << c.clock.window_bins << " is outside 2.."
        << kMaxClockBins;
  } else if (!(c.clock.max_drift_ppm > 0.0 && c.clock.max_drift_ppm < 10'000.0)) {
    err << "alignment: clock.max_drift_ppm " << c.clock.max_drift_ppm << " is outside (0, 10000)";
  } else if (c.clock.settle_us < 0) {
    err << "alignment: clock.settle_us " << c.clock.settle_us << " is negative";
  } else if (c.clock.step_back_ns <= 0 || c.clock.step_forward_ns <= 0) {
    err << "alignment: clock.step_back_ns and clock.step_forward_ns must be positive";
  }
  return err.str();
}

}  // namespace rimu::drivers::alignment
