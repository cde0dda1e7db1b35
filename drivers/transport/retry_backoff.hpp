#pragma once
// How long a source waits before it tries to reopen a device that failed: doubling from
// initial_ms up to max_ms, and back to initial_ms only once the reopened device has proved
// itself: valid frames from it spanning healthy_after_ms. An open alone earns nothing: an
// adapter that opens and fails at once (it hangs up right after the set-up) would otherwise
// be reopened every initial_ms for ever. Pure arithmetic with the time passed in, so the
// schedule is tested without timers or clocks.

#include <algorithm>
#include <cstdint>
#include <optional>

namespace rimu::drivers {

struct RetryPolicy {
  std::int64_t initial_ms = 100;  // a vanished USB adapter usually re-enumerates in ~1 s
  std::int64_t max_ms = 5000;     // an absent device costs one syscall every 5 s at most
  // A device that has delivered valid frames for this long after an open is healthy again:
  // the longest wait, so a device reopened at the cap must outlast one more wait to earn the
  // quick retry back.
  std::int64_t healthy_after_ms = 5000;
};

class RetryBackoff {
 public:
  explicit RetryBackoff(RetryPolicy policy = {}) : policy_(policy) {}

  // The delay before the next attempt; each call doubles the one after it.
  std::int64_t next_delay_ms() {
    const std::int64_t delay = std::min(policy_.max_ms, current_ms());
    ++failures_;
    first_valid_ms_.reset();
    return delay;
  }
  // A fresh start (the source started): no failures behind it.
  void reset() {
    failures_ = 0;
    first_valid_ms_.reset();
  }
  // The device opened again: the failures stand until it delivers.
  void opened() { first_valid_ms_.reset(); }
  // A valid frame from the open device at now_ms (a monotonic clock). Cheap when there is
  // nothing to forgive.
  void valid_frame(std::int64_t now_ms) {
    if (failures_ == 0) return;
    if (!first_valid_ms_) {
      first_valid_ms_ = now_ms;
    } else if (now_ms - *first_valid_ms_ >= policy_.healthy_after_ms) {
      reset();
    }
  }
  int failures() const { return failures_; }

 private:
  std::int64_t current_ms() const {
    std::int64_t d = std::max<std::int64_t>(policy_.initial_ms, 1);
    for (int i = 0; i < failures_ && d < policy_.max_ms; ++i) d *= 2;
    return d;
  }

  RetryPolicy policy_;
  int failures_ = 0;
  std::optional<std::int64_t> first_valid_ms_;  // since the last open
};

}  // namespace rimu::drivers
