// NodeSequencer: 24-bit unwrap, counter gaps, aliasing past 15, duplicates, late frames, reboots.

#include "drivers/alignment/node_sequencer.hpp"

#include <gtest/gtest.h>

namespace rimu::drivers::alignment {
namespace {

constexpr double kPeriod_us = 10'000.0;  // 100 Hz
constexpr std::int64_t kHost0_ns = 1'700'000'000'000'000'000;

// Feeds a node that samples every 10 ms from raw time `raw0`, counter `counter0`.
struct Node {
  NodeSequencer seq{kPeriod_us};
  std::int64_t node_us;
  std::uint8_t counter;
  std::int64_t host_ns = kHost0_ns;
  Node(std::int64_t raw0, std::uint8_t counter0) : node_us(raw0), counter(counter0) {}

  Arrival send() { return seq.classify(static_cast<std::uint32_t>(node_us & 0xFFFFFF), counter, host_ns + 1'000'000); }
  void step(int samples = 1) {
    node_us += std::int64_t{samples} * 10'000;
    counter = static_cast<std::uint8_t>((counter + samples) & 0x0F);
    host_ns += std::int64_t{samples} * 10'000'000;
  }
};

TEST(NodeSequencer, UnwrapsThe24BitTimestamp) {
  Node n((1 << 24) - 35'000, 3);
  EXPECT_EQ(n.send().kind, ArrivalKind::kFirst);
  std::int64_t previous = (1 << 24) - 35'000;
  for (int i = 0; i < 10; ++i) {  // crosses 2^24 after 4 samples
    n.step();
    const Arrival a = n.send();
    ASSERT_EQ(a.kind, ArrivalKind::kInOrder) << i;
    EXPECT_EQ(a.node_time_us, previous + 10'000);
    EXPECT_EQ(a.lost_delta, 0);
    previous = a.node_time_us;
  }
  EXPECT_GT(previous, std::int64_t{1} << 24);
}

TEST(NodeSequencer, CounterGapCountsLostSamples) {
  Node n(1000, 14);
  n.send();
  n.step(4);  // three lost, counter wraps 14 -> 2
  const Arrival a = n.send();
  EXPECT_EQ(a.kind, ArrivalKind::kInOrder);
  EXPECT_EQ(a.lost_delta, 3);
  EXPECT_TRUE(a.after_gap);
  EXPECT_FALSE(a.sequence_error);
}

TEST(NodeSequencer, MoreThanFifteenLostAreCountedFromNodeTime) {
  Node n(1000, 0);
  n.send();
  n.step(21);  // the counter alone would say 4 (21 mod 16 = 5 steps)
  const Arrival a = n.send();
  EXPECT_EQ(a.kind, ArrivalKind::kInOrder);
  EXPECT_EQ(a.lost_delta, 20);
  EXPECT_FALSE(a.sequence_error);
}

TEST(NodeSequencer, LongSilenceAcrossWrapsUsesHostTime) {
  Node n(5'000'000, 0);
  n.send();
  n.step(4000);  // 40 s: more than two wraps of the 24-bit timestamp
  const Arrival a = n.send();
  EXPECT_EQ(a.kind, ArrivalKind::kInOrder);
  EXPECT_EQ(a.lost_delta, 3999);
  EXPECT_EQ(a.node_time_us, 5'000'000 + 40'000'000);
}

TEST(NodeSequencer, DuplicateIsDropped) {
  Node n(1000, 5);
  n.send();
  n.step();
  n.send();
  const Arrival a = n.send();
  EXPECT_EQ(a.kind, ArrivalKind::kDuplicate);
  EXPECT_FALSE(a.sequence_error);
}

TEST(NodeSequencer, LateFrameIsOutOfOrderAndFillsItsGap) {
  Node n(1000, 5);
  n.send();
  n.step(2);
  const Arrival ahead = n.send();  // sample 2 overtook sample 1
  EXPECT_EQ(ahead.lost_delta, 1);
  const Arrival late = n.seq.classify(11'000, 6, n.host_ns + 2'000'000);
  EXPECT_EQ(late.kind, ArrivalKind::kOutOfOrder);
  EXPECT_EQ(late.lost_delta, -1);
  EXPECT_EQ(late.node_time_us, 11'000);
  // The same late frame again is a duplicate, not a second fill.
  EXPECT_EQ(n.seq.classify(11'000, 6, n.host_ns + 3'000'000).kind, ArrivalKind::kDuplicate);
  // And an old one that was never lost is a duplicate too.
  EXPECT_EQ(n.seq.classify(1'000, 5, n.host_ns + 3'000'000).kind, ArrivalKind::kDuplicate);
}

TEST(NodeSequencer, TimestampBackWithoutCounterGapIsAReboot) {
  Node n(9'000'000, 7);
  n.send();
  n.step();
  n.send();
  // Rebooted: clock restarts near zero, counter carries on +1.
  const Arrival a = n.seq.classify(20'000, 9, n.host_ns + 50'000'000);
  EXPECT_EQ(a.kind, ArrivalKind::kRestart);
  EXPECT_EQ(a.node_time_us, 20'000);
  // The new timeline continues normally.
  const Arrival b = n.seq.classify(30'000, 10, n.host_ns + 60'000'000);
  EXPECT_EQ(b.kind, ArrivalKind::kInOrder);
  EXPECT_EQ(b.node_time_us, 30'000);
  EXPECT_EQ(b.lost_delta, 0);
}

TEST(NodeSequencer, RebootWithCounterResetToZeroIsAReboot) {
  Node n(9'000'000, 7);
  n.send();
  const Arrival a = n.seq.classify(20'000, 0, n.host_ns + 50'000'000);
  EXPECT_EQ(a.kind, ArrivalKind::kRestart);
}

TEST(NodeSequencer, ClockJumpingFarAheadOfHostTimeIsAReboot) {
  Node n(1'000'000, 7);
  n.send();
  // 20 ms of host time, 5 s of node time, counter +1: a new clock, not 499 lost samples.
  const Arrival a = n.seq.classify(6'000'000, 8, n.host_ns + 21'000'000);
  EXPECT_EQ(a.kind, ArrivalKind::kRestart);
}

TEST(NodeSequencer, CounterDisagreeingWithTimeIsFlagged) {
  Node n(1000, 3);
  n.send();
  // One period on, but the counter jumped by 2.
  const Arrival a = n.seq.classify(11'000, 5, n.host_ns + 11'000'000);
  EXPECT_EQ(a.kind, ArrivalKind::kInOrder);
  EXPECT_TRUE(a.sequence_error);
  EXPECT_EQ(a.lost_delta, 0);  // the timestamp is believed
}

TEST(NodeSequencer, ResetStartsOver) {
  Node n(1000, 3);
  n.send();
  n.seq.reset();
  EXPECT_EQ(n.send().kind, ArrivalKind::kFirst);
}

}  // namespace
}  // namespace rimu::drivers::alignment
