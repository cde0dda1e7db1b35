#pragma once
// The live daemon's time base: CLOCK_MONOTONIC shifted so that it read the wall clock
// (CLOCK_REALTIME) when rimud started. The pipeline, the aligner's host times and the
// epochs' deadlines all run on it, so a step of the wall clock (either way) neither holds
// the next epoch back by the size of the step nor bunches epochs up: stale nodes are
// reported within the latency budget whatever the wall clock does. The wall clock is used
// for what a person reads: HEALTH's times are schedule times plus wall_offset_ns(), and the
// recorder logs the kernel's own (wall clock) stamps.
//
// Pure: both clocks' readings come in as arguments (tests step the wall clock at will).
// A replay never uses it: there the log's stamps are the time base, passed in as before.

#include <algorithm>
#include <cstdint>

#include "drivers/alignment/saturating_time.hpp"

namespace rimu::daemon {

// Both host clocks read at (nearly) one instant.
struct HostClockReading {
  std::int64_t realtime_ns = 0;
  std::int64_t monotonic_ns = 0;
};

class ScheduleClock {
 public:
  // The oldest a frame can plausibly be when it is read: the socket's receive queue at the
  // bus's full rate holds well under this. A wall-clock stamp that looks older (the clock
  // stepped forward between the kernel's stamp and the read) or newer than the read (it
  // stepped back) was taken across a step; such a frame is placed at the bound or at the read.
  static constexpr std::int64_t kMaxFrameAge_ns = 250'000'000;

  explicit ScheduleClock(HostClockReading at_start)
      : monotonic_to_schedule_ns_(at_start.realtime_ns - at_start.monotonic_ns) {}

  std::int64_t now_ns(HostClockReading r) const { return r.monotonic_ns + monotonic_to_schedule_ns_; }

  // How far the wall clock has moved from the schedule since the start: the sum of its steps
  // and slews. Zero until the wall clock is stepped (and microseconds a day under NTP's slew).
  std::int64_t wall_offset_ns(HostClockReading r) const { return r.realtime_ns - now_ns(r); }

  // The schedule time of a frame the kernel (or a source) stamped with the wall clock at
  // stamp_realtime_ns and that was read at r: its age by the wall clock, taken back from now.
  std::int64_t frame_time_ns(std::int64_t stamp_realtime_ns, HostClockReading r) const {
    const std::int64_t age_ns = std::clamp<std::int64_t>(
        drivers::alignment::saturating_sub(r.realtime_ns, stamp_realtime_ns), 0, kMaxFrameAge_ns);
    return now_ns(r) - age_ns;
  }

 private:
  std::int64_t monotonic_to_schedule_ns_;
};

}  // namespace rimu::daemon
