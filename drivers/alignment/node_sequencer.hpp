#pragma once
// NodeSequencer: one node's raw 24-bit timestamps and 4-bit rolling counters, turned into a
// 64-bit node time and a verdict per arrival (protocol.md, Timing and byte 7).
//
// The counter tells lost samples only modulo 16; the timestamp tells them at any count but
// wraps every 16.777216 s; the host receive time tells how many wraps a long silence spanned.
// Each covers the others' blind spot. Pure and fixed-size (a 64-sample reorder window).

#include <cstdint>

namespace rimu::drivers::alignment {

inline constexpr std::int64_t kNodeTimeWrap_us = std::int64_t{1} << 24;
// A frame older than the last one by at most this much, whose counter agrees, is a late
// (out-of-order) frame; further back it must be a new clock: the node rebooted.
inline constexpr std::int64_t kMaxReorder_us = 1'000'000;
// No frame waits this long for the bus; node time running ahead of host time by more means
// the node's clock jumped (a reboot onto a later timestamp).
inline constexpr std::int64_t kMaxPlausibleLatency_us = 1'000'000;
// A sample's node time must sit within this fraction of a period of its node's sampling grid.
inline constexpr double kSamplingPhaseTolerance_periods = 0.25;

enum class ArrivalKind : std::uint8_t {
  kFirst,       // first sample seen from this node
  kInOrder,     // next sample, possibly after `lost` lost ones
  kDuplicate,   // a sample already seen (same instant): drop
  kOutOfOrder,  // older than the newest accepted one: drop
  kRestart,     // the node's clock restarted (reboot): a new timeline begins with this sample
};

struct Arrival {
  ArrivalKind kind = ArrivalKind::kFirst;
  std::int64_t node_time_us = 0;  // unwrapped; for kRestart, in the new timeline
  // Samples lost before this one (kInOrder); -1 when a late frame fills a slot that an
  // earlier gap had counted as lost (kOutOfOrder).
  std::int64_t lost_delta = 0;
  bool after_gap = false;       // kInOrder with lost samples between it and the previous
  bool sequence_error = false;  // counter and timestamp disagree; the timestamp was believed
};

class NodeSequencer {
 public:
  explicit NodeSequencer(double sample_period_us) : period_us_(sample_period_us) {}

  Arrival classify(std::uint32_t raw_node_time_us, std::uint8_t counter, std::int64_t host_time_ns);
  void reset() { has_last_ = false; }

 private:
  Arrival begin(std::uint32_t raw, std::uint8_t counter, std::int64_t host_time_ns, ArrivalKind kind);

  double period_us_;
  bool has_last_ = false;
  std::uint32_t last_raw_ = 0;
  std::uint8_t last_counter_ = 0;
  std::int64_t last_host_ns_ = 0;
  std::int64_t last_node_us_ = 0;
  // Bit i: the sample i periods before the newest accepted one has been seen.
  std::uint64_t seen_mask_ = 0;
};

}  // namespace rimu::drivers::alignment
