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
#include <optional>

#include "drivers/alignment/saturating_time.hpp"

namespace rimu::daemon {

// Both host clocks read at (nearly) one instant.
struct HostClockReading {
  std::int64_t realtime_ns = 0;
  std::int64_t monotonic_ns = 0;
};

// Both clocks read as one instant: CLOCK_MONOTONIC first, then CLOCK_REALTIME, then
// CLOCK_MONOTONIC again to see how long the pair took. A reading's schedule time (its first
// monotonic) is then never later than its wall-clock read, so a step found between two
// readings came after the earlier one's schedule time: the bound ScheduleClock::observe
// keeps, sound even when the step falls inside a reading. (Read the other way round, a
// reader preempted between its two reads, by a step or anything else, could see a step
// after a frame the kernel stamped after it, and map that frame with the offset of before
// the step: 2 h early after `date -s` 2 h back, a node clock step.) A pair split by a
// preemption (an emulated CPU, a busy host: milliseconds) looks like a step of the wall
// clock by that much and misplaces the frames around it: so it is read again, a few times
// at most, and the tightest pair is kept.
template <class ReadMonotonic, class ReadRealtime>
HostClockReading read_clock_pair(ReadMonotonic&& read_monotonic, ReadRealtime&& read_realtime) {
  constexpr std::int64_t kMaxSpread_ns = 100'000;  // a tenth of ScheduleClock's step threshold
  constexpr int kAttempts = 4;
  HostClockReading best;
  std::int64_t best_spread = 0;
  for (int i = 0; i < kAttempts; ++i) {
    const std::int64_t monotonic = read_monotonic();
    const std::int64_t realtime = read_realtime();
    const std::int64_t spread = read_monotonic() - monotonic;
    if (i == 0 || spread < best_spread) {
      best = {realtime, monotonic};
      best_spread = spread;
    }
    if (best_spread <= kMaxSpread_ns) break;
  }
  return best;
}

class ScheduleClock {
 public:
  // A change of the wall clock's offset from the schedule by more than this between two
  // readings is a step. NTP's slew moves it by at most 0.5 ms a second, and the loop reads the
  // clocks at every frame and every epoch deadline.
  static constexpr std::int64_t kStepThreshold_ns = 1'000'000;

  explicit ScheduleClock(HostClockReading at_start)
      : monotonic_to_schedule_ns_(at_start.realtime_ns - at_start.monotonic_ns), last_read_ns_(at_start.realtime_ns) {}

  std::int64_t now_ns(HostClockReading r) const { return at_monotonic_ns(r.monotonic_ns); }
  // Where only the schedule's time is wanted (a timer's delay, a latency): the monotonic
  // clock alone, not a reading of both.
  std::int64_t at_monotonic_ns(std::int64_t monotonic_ns) const { return monotonic_ns + monotonic_to_schedule_ns_; }

  // How far the wall clock has moved from the schedule since the start: the sum of its steps
  // and slews. Zero until the wall clock is stepped (and microseconds a day under NTP's slew).
  std::int64_t wall_offset_ns(HostClockReading r) const { return r.realtime_ns - now_ns(r); }

  // Notes a reading, to tell frames stamped before the latest step from those after it. The
  // step happened after the previous reading: the earliest instant a new offset can apply.
  void observe(HostClockReading r) {
    const std::int64_t offset = wall_offset_ns(r);
    if (offset - offset_ns_ > kStepThreshold_ns || offset_ns_ - offset > kStepThreshold_ns) {
      step_at_ns_ = last_read_ns_;
      offset_before_step_ns_ = offset_ns_;
    }
    offset_ns_ = offset;
    last_read_ns_ = now_ns(r);
  }

  // The schedule time of a frame the kernel (SO_TIMESTAMPNS) or a source stamped with the
  // wall clock at stamp_realtime_ns and that was read at r: the stamp less the wall clock's
  // offset when it was taken. Its true age is kept however old it is (a loop that fell
  // behind, a guest that stalled: seconds of backlog in the socket). A stamp that maps to
  // before the latest step (a step forward) or after the read (a step back) was taken before
  // the step, with the offset of then: the socket's backlog at a step keeps its times (placed
  // at the read, a second of it bunched up and the node clock models saw a step). What still
  // maps to after the read (a source's stamp from the future) is placed at the read.
  std::int64_t frame_time_ns(std::int64_t stamp_realtime_ns, HostClockReading r) {
    observe(r);
    using drivers::alignment::saturating_sub;
    std::int64_t t = saturating_sub(stamp_realtime_ns, offset_ns_);
    const std::int64_t now = now_ns(r);
    if (step_at_ns_ && (t < *step_at_ns_ || t > now)) t = saturating_sub(stamp_realtime_ns, offset_before_step_ns_);
    return std::min(t, now);
  }

 private:
  std::int64_t monotonic_to_schedule_ns_;
  std::int64_t offset_ns_ = 0;              // at the latest reading
  std::int64_t last_read_ns_ = 0;           // the latest reading's schedule time
  std::optional<std::int64_t> step_at_ns_;  // the latest step came after this schedule time
  std::int64_t offset_before_step_ns_ = 0;
};

}  // namespace rimu::daemon
