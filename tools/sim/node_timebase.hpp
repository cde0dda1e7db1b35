#pragma once
// When one node samples, and what its own clock and counter say when it does (protocol.md,
// "Timing"): a free-running clock with an offset and a drift, samples every nominal period
// of that clock, the 24-bit timestamp wrap, the 4-bit rolling counter, and an optional reboot
// after which the clock starts again near 0.

#include <cstdint>

#include "tools/sim/node_parameters.hpp"

namespace rimu::sim {

struct SampleInstant {
  double time_s = 0.0;             // true time since the scenario started
  std::uint32_t node_time_us = 0;  // the node's timestamp, modulo 2^24
  std::uint8_t counter = 0;        // modulo 16
  bool first_after_reboot = false;
};

class NodeTimebase {
 public:
  NodeTimebase(const NodeParameters& node, double rate_hz, double duration_s);

  // The next sampling instant before the end of the scenario; false when there is none.
  bool next(SampleInstant& out);

  std::uint64_t samples() const { return samples_; }

 private:
  void start_segment(double boot_time_s, double boot_clock_us, double phase_us);

  double period_us_;
  double true_s_per_node_us_;  // 1e-6 / (1 + drift)
  double duration_s_;
  bool reboot_pending_;
  double reboot_at_s_;
  double reboot_gap_s_;
  CounterAfterReboot reboot_counter_;
  double reboot_clock_us_;
  double reboot_phase_us_;

  double boot_time_s_ = 0.0;    // true time the current clock segment started
  double boot_clock_us_ = 0.0;  // node clock then
  double phase_us_ = 0.0;
  std::uint64_t index_ = 0;   // samples in this segment
  std::uint8_t counter_ = 0;  // counter of the next sample
  bool after_reboot_ = false;
  std::uint64_t samples_ = 0;
};

}  // namespace rimu::sim
