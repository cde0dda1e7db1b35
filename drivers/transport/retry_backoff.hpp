#pragma once
// How long a source waits before it tries to reopen a device that failed: doubling from
// initial_ms up to max_ms, back to initial_ms once the device has been opened again. Pure
// arithmetic, so the schedule is tested without timers.

#include <algorithm>
#include <cstdint>

namespace rimu::drivers {

struct RetryPolicy {
  std::int64_t initial_ms = 100;  // a vanished USB adapter usually re-enumerates in ~1 s
  std::int64_t max_ms = 5000;     // an absent device costs one syscall every 5 s at most
};

class RetryBackoff {
 public:
  explicit RetryBackoff(RetryPolicy policy = {}) : policy_(policy) {}

  // The delay before the next attempt; each call doubles the one after it.
  std::int64_t next_delay_ms() {
    const std::int64_t delay = std::min(policy_.max_ms, current_ms());
    ++failures_;
    return delay;
  }
  void reset() { failures_ = 0; }
  int failures() const { return failures_; }

 private:
  std::int64_t current_ms() const {
    std::int64_t d = std::max<std::int64_t>(policy_.initial_ms, 1);
    for (int i = 0; i < failures_ && d < policy_.max_ms; ++i) d *= 2;
    return d;
  }

  RetryPolicy policy_;
  int failures_ = 0;
};

}  // namespace rimu::drivers
