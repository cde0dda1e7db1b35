#pragma once
// The recent accepted samples of one node, in node-time order, for interpolation: a ring of
// fixed capacity addressed by absolute sequence numbers, so a reader's cursor survives the
// ring moving on. No allocation.

#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/alignment/aligner_config.hpp"

namespace rimu::drivers::alignment {

struct HistorySample {
  std::int64_t node_time_us = 0;
  double specific_force_mps2 = 0.0;
  std::uint8_t status = 0;  // NodeStatusFlag bits
  bool has_value = false;
  bool after_gap = false;  // samples were lost between the previous entry and this one
};

class SampleHistory {
 public:
  static constexpr std::size_t kCapacity = kSampleHistoryCapacity;
  static_assert((kCapacity & (kCapacity - 1)) == 0, "capacity must be a power of two");

  // Returns false when the oldest entry had to be pushed out to make room.
  bool push(const HistorySample& s) {
    const bool room = end_ - begin_ < kCapacity;
    if (!room) ++begin_;
    ring_[end_ & (kCapacity - 1)] = s;
    ++end_;
    return room;
  }
  void clear() { begin_ = end_; }
  // Forget entries before absolute position `position` (never past the newest).
  void drop_before(std::uint64_t position) {
    if (position > end_) position = end_;
    if (position > begin_) begin_ = position;
  }

  bool empty() const { return begin_ == end_; }
  std::uint64_t begin() const { return begin_; }
  std::uint64_t end() const { return end_; }
  const HistorySample& at(std::uint64_t position) const { return ring_[position & (kCapacity - 1)]; }
  const HistorySample& newest() const { return at(end_ - 1); }

 private:
  std::array<HistorySample, kCapacity> ring_{};
  std::uint64_t begin_ = 0;
  std::uint64_t end_ = 0;
};

}  // namespace rimu::drivers::alignment
