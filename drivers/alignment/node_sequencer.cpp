#include "drivers/alignment/node_sequencer.hpp"

#include <cmath>

#include "drivers/alignment/saturating_time.hpp"

namespace rimu::drivers::alignment {
namespace {

constexpr std::uint32_t kRawMask = 0xFFFFFF;
constexpr std::int64_t kHalfWrap_us = kNodeTimeWrap_us / 2;
constexpr int kReorderSlots = 64;

int mod16(std::int64_t v) { return static_cast<int>(((v % 16) + 16) % 16); }

}  // namespace

Arrival NodeSequencer::begin(std::uint32_t raw, std::uint8_t counter, std::int64_t host_time_ns, ArrivalKind kind) {
  has_last_ = true;
  last_raw_ = raw;
  last_counter_ = counter;
  last_host_ns_ = host_time_ns;
  last_node_us_ = raw;
  seen_mask_ = 1;
  Arrival a;
  a.kind = kind;
  a.node_time_us = raw;
  return a;
}

Arrival NodeSequencer::classify(std::uint32_t raw_node_time_us, std::uint8_t counter, std::int64_t host_time_ns) {
  const std::uint32_t raw = raw_node_time_us & kRawMask;
  counter = static_cast<std::uint8_t>(counter & 0x0F);
  if (!has_last_) return begin(raw, counter, host_time_ns, ArrivalKind::kFirst);

  const auto wrapped_delta = static_cast<std::int64_t>((raw - last_raw_) & kRawMask);
  const std::int64_t host_delta_us = saturating_sub(host_time_ns, last_host_ns_) / 1000;
  std::int64_t delta_us = 0;  // node time since the newest accepted sample
  const bool long_silence = host_delta_us >= kHalfWrap_us;
  if (!long_silence) {
    delta_us = wrapped_delta >= kHalfWrap_us ? wrapped_delta - kNodeTimeWrap_us : wrapped_delta;
  } else {
    // Over 8 s of silence: as many wraps as the host clock says have passed.
    const double wraps =
        std::round(static_cast<double>(host_delta_us - wrapped_delta) / static_cast<double>(kNodeTimeWrap_us));
    delta_us = wrapped_delta + static_cast<std::int64_t>(wraps) * kNodeTimeWrap_us;
  }

  const double periods = static_cast<double>(delta_us) / period_us_;
  const auto steps = static_cast<std::int64_t>(std::llround(periods));
  const bool on_phase = std::abs(periods - static_cast<double>(steps)) <= kSamplingPhaseTolerance_periods;
  const int counter_steps = mod16(static_cast<int>(counter) - static_cast<int>(last_counter_));
  const bool counter_agrees = mod16(steps) == counter_steps;

  Arrival a;
  if (steps == 0) {
    a.kind = ArrivalKind::kDuplicate;
    a.node_time_us = last_node_us_ + delta_us;
    a.sequence_error = counter_steps != 0;
    return a;
  }

  if (steps < 0) {
    const std::int64_t back = -steps;
    if (!long_silence && on_phase && counter_agrees && -delta_us <= kMaxReorder_us) {
      a.node_time_us = last_node_us_ + delta_us;
      if (back < kReorderSlots && ((seen_mask_ >> back) & 1U) != 0) {
        a.kind = ArrivalKind::kDuplicate;
        return a;
      }
      a.kind = ArrivalKind::kOutOfOrder;
      if (back < kReorderSlots) {
        seen_mask_ |= std::uint64_t{1} << back;
        a.lost_delta = -1;
      }
      return a;
    }
    // The timestamp jumped back and the counter does not follow it: a new clock.
    return begin(raw, counter, host_time_ns, ArrivalKind::kRestart);
  }

  const bool ahead_of_host = delta_us - host_delta_us > kMaxPlausibleLatency_us;
  if (ahead_of_host || (long_silence && !(on_phase && counter_agrees)) || (!on_phase && !counter_agrees)) {
    return begin(raw, counter, host_time_ns, ArrivalKind::kRestart);
  }

  a.kind = ArrivalKind::kInOrder;
  a.lost_delta = steps - 1;
  a.after_gap = steps > 1;
  a.sequence_error = !on_phase || !counter_agrees;
  last_node_us_ += delta_us;
  a.node_time_us = last_node_us_;
  last_raw_ = raw;
  last_counter_ = counter;
  last_host_ns_ = host_time_ns;
  seen_mask_ = steps >= kReorderSlots ? 1U : (seen_mask_ << steps) | 1U;
  return a;
}

}  // namespace rimu::drivers::alignment
