// Host times at the end of int64 nanoseconds (April 2262), where a candump log's largest
// time (9223372035 s) still leaves less than two seconds. fuzz_pipeline found that a latency
// budget above ~0.85 s overflowed `epoch + budget` in EpochAligner (UBSan: signed overflow)
// and that the release build then never left EpochAligner::poll: `rimud --replay` of such a
// log spun at 100 % CPU and ignored SIGTERM. docs/robustness.md, "candump timestamps at the
// top of the range".

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/alignment/epoch_aligner.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "replay/candump/candump_line.hpp"
#include "tests/daemon/rimud_process.hpp"

namespace rimu::robustness {
namespace {

using drivers::alignment::AlignedEpoch;
using drivers::alignment::AlignerConfig;
using drivers::alignment::EpochAligner;

constexpr std::int64_t kEndOfTime_ns = std::numeric_limits<std::int64_t>::max();
// The largest time a candump log can hold (replay/candump: seconds up to INT64_MAX/1e9 - 1).
constexpr std::int64_t kLatestCandump_ns = 9'223'372'035'000'000'000;
constexpr std::int64_t kPeriod_ns = 10'000'000;  // 100 Hz

drivers::NodeSample sample_of(int node, std::int64_t round, std::int64_t start_ns) {
  drivers::NodeSample s;
  s.node = node;
  s.node_time_us = static_cast<std::uint32_t>((round * 10'000 + std::int64_t{node} * 1'000) & 0xFFFFFF);
  s.counter = static_cast<std::uint8_t>(round & 0x0F);
  s.has_value = true;
  s.specific_force_mps2 = 1.0 + 0.1 * node;
  s.host_time_ns = start_ns + round * kPeriod_ns + 300'000 + std::int64_t{100'000} * node;
  return s;
}

// Polls like the pipeline does, but gives up (a failure, not a hang) past `limit` epochs:
// before the fix the release build emitted epochs here without end.
struct BoundedPoll {
  std::vector<AlignedEpoch> epochs;
  std::size_t limit = 10'000;
  void operator()(EpochAligner& aligner, std::int64_t now_ns) {
    aligner.poll(now_ns, [&](const AlignedEpoch& e) {
      epochs.push_back(e);
      if (epochs.size() > limit) throw std::runtime_error("poll does not end");
    });
  }
};

AlignerConfig config_with_budget(std::int64_t budget_ns, int nodes) {
  AlignerConfig c;
  c.node_count = nodes;
  c.sample_rate_hz = 100.0;
  c.epoch_rate_hz = 100.0;
  c.latency_budget_ns = budget_ns;
  c.max_backlog_ns = std::max(c.max_backlog_ns, budget_ns);
  return c;
}

void expect_consecutive_grid(const std::vector<AlignedEpoch>& epochs) {
  for (std::size_t i = 1; i < epochs.size(); ++i) {
    ASSERT_EQ(epochs[i].index, epochs[i - 1].index + 1) << "epoch " << i;
    ASSERT_EQ(epochs[i].host_time_ns, epochs[i].index * kPeriod_ns) << "epoch " << i;
  }
}

TEST(EndOfTime, ALongLatencyBudgetAtTheTopOfTheCandumpRangeEmitsEachEpochOnce) {
  for (const std::int64_t budget_ns : {850'000'000LL, 1'000'000'000LL, 1'250'000'000LL}) {
    SCOPED_TRACE("budget " + std::to_string(budget_ns) + " ns");
    EpochAligner aligner(config_with_budget(budget_ns, 4));
    BoundedPoll poll;
    for (std::int64_t r = 0; r < 90; ++r) {
      for (int node = 1; node <= 4; ++node) {
        const drivers::NodeSample s = sample_of(node, r, kLatestCandump_ns);
        aligner.push(s);
        ASSERT_NO_THROW(poll(aligner, s.host_time_ns));
      }
    }
    // The last moment there is: every epoch up to the newest samples is due.
    ASSERT_NO_THROW(poll(aligner, kEndOfTime_ns));
    ASSERT_FALSE(poll.epochs.empty());
    expect_consecutive_grid(poll.epochs);
    // At the last instant every epoch up to it is due (the deadlines past the end of int64
    // saturate there): from the first sample's instant, 9223372035.0 s, to the last grid time.
    EXPECT_EQ(poll.epochs.back().index, kEndOfTime_ns / kPeriod_ns);
    EXPECT_LE(poll.epochs.front().host_time_ns, kLatestCandump_ns + kPeriod_ns);
    EXPECT_GE(poll.epochs.size(), 180U);
    EXPECT_LE(poll.epochs.size(), 187U);
    EXPECT_EQ(aligner.stats().epochs, poll.epochs.size());
    EXPECT_EQ(aligner.stats().epochs_skipped, 0U);
    // Polling again at the end of time emits nothing more, and nothing is due after it.
    const std::size_t before = poll.epochs.size();
    ASSERT_NO_THROW(poll(aligner, kEndOfTime_ns));
    EXPECT_EQ(poll.epochs.size(), before);
    if (const auto deadline = aligner.next_deadline_ns()) {
      EXPECT_GT(*deadline, poll.epochs.back().host_time_ns);  // saturated, never wrapped
    }
  }
}

TEST(EndOfTime, AGridThatRunsOffTheEndStopsAndAClockStepBackStillResynchronises) {
  EpochAligner aligner(config_with_budget(1'000'000'000, 2));
  BoundedPoll poll;
  // Samples within one period of the last representable nanosecond: the next grid time is
  // past it.
  const std::int64_t start_ns = kEndOfTime_ns - 5 * kPeriod_ns;
  for (std::int64_t r = 0; r < 5; ++r) {
    for (int node = 1; node <= 2; ++node) {
      const drivers::NodeSample s = sample_of(node, r, start_ns);
      if (s.host_time_ns < start_ns) continue;  // cannot happen; keeps the sum honest
      aligner.push(s);
      ASSERT_NO_THROW(poll(aligner, s.host_time_ns));
    }
  }
  ASSERT_NO_THROW(poll(aligner, kEndOfTime_ns));
  ASSERT_NO_THROW(poll(aligner, kEndOfTime_ns));
  expect_consecutive_grid(poll.epochs);
  EXPECT_LE(poll.epochs.size(), 5U);
  for (const AlignedEpoch& e : poll.epochs) EXPECT_GT(e.host_time_ns, start_ns - kPeriod_ns);
  // The grid has run off the end: nothing is ever due again...
  EXPECT_FALSE(aligner.next_deadline_ns().has_value());
  // ...until the host clock is stepped back to 2026, which resynchronises the grid there.
  // The grid moves once the clock has stayed back for the backlog (1 s), not on one old time.
  const std::int64_t stepped_ns = 1'780'000'000'000'000'000;
  const std::size_t before = poll.epochs.size();
  ASSERT_NO_THROW(poll(aligner, stepped_ns));
  EXPECT_EQ(aligner.stats().grid_resyncs, 0U);
  EXPECT_EQ(poll.epochs.size(), before);
  const std::int64_t now_2026_ns = stepped_ns + 1'000'000'000;
  ASSERT_NO_THROW(poll(aligner, now_2026_ns));
  EXPECT_EQ(aligner.stats().grid_resyncs, 1U);
  ASSERT_TRUE(aligner.next_deadline_ns().has_value());
  EXPECT_LE(*aligner.next_deadline_ns(), now_2026_ns + 2 * 1'000'000'000LL);
  for (std::size_t i = before; i < poll.epochs.size(); ++i) {
    EXPECT_LE(poll.epochs[i].host_time_ns, now_2026_ns);
  }
}

TEST(EndOfTime, HostTimesAtTheBottomOfTheRangeNeverOverflow) {
  // No source writes times before 1970, but a virtual-source record carries any int64.
  EpochAligner aligner(config_with_budget(1'000'000'000, 2));
  BoundedPoll poll;
  const std::int64_t start_ns = std::numeric_limits<std::int64_t>::min() + 2 * kPeriod_ns;
  for (std::int64_t r = 0; r < 50; ++r) {
    for (int node = 1; node <= 2; ++node) {
      const drivers::NodeSample s = sample_of(node, r, start_ns);
      aligner.push(s);
      ASSERT_NO_THROW(poll(aligner, s.host_time_ns));
    }
  }
  expect_consecutive_grid(poll.epochs);
  const std::size_t at_the_bottom = poll.epochs.size();
  EXPECT_GE(at_the_bottom, 40U);
  // From the bottom of the range to the top in one step: the backlog is skipped, counted.
  ASSERT_NO_THROW(poll(aligner, kEndOfTime_ns));
  EXPECT_GT(aligner.stats().epochs_skipped, 1'000'000'000U);
  const std::vector<AlignedEpoch> at_the_top(poll.epochs.begin() + static_cast<std::ptrdiff_t>(at_the_bottom),
                                             poll.epochs.end());
  expect_consecutive_grid(at_the_top);
  for (const AlignedEpoch& e : at_the_top) {
    EXPECT_GE(e.host_time_ns, kEndOfTime_ns - 3'000'000'000LL);
  }
  // No more than the backlog the aligner keeps (1 s) plus the budget's worth.
  EXPECT_LE(at_the_top.size(), 201U);
}

// The same through the real binary: the finding's reproducer, 90 rounds of 7 nodes dated
// 2262 with a 1 s latency budget. Before the fix this never ended.
TEST(EndOfTime, RimudReplaysALogDated2262WithALongBudgetAndExits) {
  const std::string dir = test::make_temp_dir("end-of-time");
  test::write_file(dir + "/budget1s.toml", "[alignment]\nlatency_budget_us = 1000000\n");
  const drivers::NodeIdMap map(drivers::NodeIdMap::kDefaultBase, 7);
  std::string log;
  for (std::int64_t r = 0; r < 90; ++r) {
    for (int node = 1; node <= 7; ++node) {
      const drivers::NodeSample s = sample_of(node, r, kLatestCandump_ns + kPeriod_ns * 9);
      replay::append_candump_line(log, s.host_time_ns, "can0", drivers::encode_sample(s, map));
    }
  }
  test::write_file(dir + "/year2262.log", log);
  test::RunningProcess rimud(
      {RIMUD_BINARY, "--config", dir + "/budget1s.toml", "--replay", dir + "/year2262.log", "--speed", "max"});
  const int status = rimud.wait(30'000);
  if (status == -1) rimud.signal(SIGKILL);
  ASSERT_EQ(status, 0) << "rimud did not finish the replay in 30 s\n" << rimud.err();
  EXPECT_NE(rimud.err().find("rimud: replayed"), std::string::npos) << rimud.err();
  const auto lines = test::parse_json_lines(rimud.out());
  ASSERT_FALSE(lines.empty());
  EXPECT_GE(lines.back()["epoch"].get<int>(), 80) << lines.back().dump();
  (void)std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
}  // namespace rimu::robustness
