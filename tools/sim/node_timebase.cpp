#include "tools/sim/node_timebase.hpp"

#include <cmath>

namespace rimu::sim {
namespace {

constexpr std::uint64_t kNodeClockModulus_us = 1ULL << 24U;

}  // namespace

NodeTimebase::NodeTimebase(const NodeParameters& node, double rate_hz, double duration_s)
    : period_us_(1e6 / rate_hz),
      true_s_per_node_us_(1e-6 / (1.0 + node.drift_ppm * 1e-6)),
      duration_s_(duration_s),
      reboot_pending_(node.reboots),
      reboot_at_s_(node.reboot_at_s),
      reboot_gap_s_(node.reboot_gap_s),
      reboot_counter_(node.reboot_counter),
      reboot_clock_us_(node.reboot_clock_us),
      reboot_phase_us_(node.reboot_phase_us),
      counter_(static_cast<std::uint8_t>(node.counter_start & 0xF)) {
  start_segment(0.0, node.offset_us, node.phase_us);
}

void NodeTimebase::start_segment(double boot_time_s, double boot_clock_us, double phase_us) {
  boot_time_s_ = boot_time_s;
  boot_clock_us_ = boot_clock_us;
  phase_us_ = phase_us;
  index_ = 0;
}

bool NodeTimebase::next(SampleInstant& out) {
  // Samples are indexed from the segment's start rather than accumulated, so a long run does
  // not pile up rounding.
  double since_boot_us = phase_us_ + static_cast<double>(index_) * period_us_;
  double t = boot_time_s_ + since_boot_us * true_s_per_node_us_;
  if (reboot_pending_ && t >= reboot_at_s_) {
    reboot_pending_ = false;
    start_segment(reboot_at_s_ + reboot_gap_s_, reboot_clock_us_, reboot_phase_us_);
    if (reboot_counter_ == CounterAfterReboot::restarts) counter_ = 0;
    after_reboot_ = true;
    since_boot_us = phase_us_;
    t = boot_time_s_ + since_boot_us * true_s_per_node_us_;
  }
  if (t >= duration_s_) return false;
  const double clock_us = boot_clock_us_ + since_boot_us;
  out.time_s = t;
  out.node_time_us =
      static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::floor(clock_us)) % kNodeClockModulus_us);
  out.counter = counter_;
  out.first_after_reboot = after_reboot_;
  after_reboot_ = false;
  counter_ = static_cast<std::uint8_t>((counter_ + 1U) & 0xFU);
  ++index_;
  ++samples_;
  return true;
}

}  // namespace rimu::sim
