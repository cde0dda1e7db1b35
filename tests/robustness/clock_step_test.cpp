// The wall clock stepped under the live daemon (docs/robustness.md, "wall clock stepped"):
// boards without an RTC, NTP or GPS setting the clock, `date -s`. The pipeline runs on the
// schedule clock (daemon/pipeline/schedule_clock.hpp); here a simulated host steps
// CLOCK_REALTIME either way under a loop that does what LiveDaemon::on_frame and
// arm_deadline do, on a silent bus and on a busy one. The real daemon with `date -s` is
// tests/system/daemon/steps/70-clock-step.sh.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/config/config_loader.hpp"
#include "daemon/json/health_json.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "daemon/pipeline/schedule_clock.hpp"
#include "replay/iso_time.hpp"
#include "tests/robustness/node_traffic.hpp"

namespace rimu::robustness {
namespace {

using daemon::HostClockReading;
using daemon::ScheduleClock;
using fdi::SensorState;

constexpr int kNodeCount = 7;
constexpr double kBusRate_hz = 100.0;
constexpr std::int64_t kBoot_ns = 5'000'000'000;  // CLOCK_MONOTONIC when the run starts

// CLOCK_MONOTONIC, and CLOCK_REALTIME as monotonic plus an offset the test steps. At the
// start the wall clock reads NodeTraffic's kStart_ns.
struct SimulatedHost {
  std::int64_t monotonic_ns = kBoot_ns;
  std::int64_t wall_minus_monotonic_ns = kStart_ns - kBoot_ns;
  HostClockReading read() const { return {monotonic_ns + wall_minus_monotonic_ns, monotonic_ns}; }
};

struct Emitted {
  std::int64_t monotonic_ns;  // when the loop emitted it
  std::int64_t epoch_ns;      // its time on the schedule clock
  bool all_stale;
  bool all_ok;
};

// The live loop on a simulated host: frames stamped by the "kernel" with the wall clock at
// the instant they arrive, the deadline timer a steady timer armed for (deadline - now).
struct SimulatedLoop {
  SimulatedHost host;
  ScheduleClock clock{host.read()};
  daemon::Pipeline pipeline{daemon::embedded_default_config()};
  NodeTraffic traffic{kNodeCount, kBusRate_hz};
  std::vector<Emitted> emitted;
  std::int64_t last_frame_monotonic_ns = 0;

  SimulatedLoop() {
    pipeline.set_epoch_listener([this](const daemon::EpochReport& r) {
      bool stale = true;
      bool ok = true;
      for (int k = 0; k < kNodeCount; ++k) {
        const SensorState s = r.health.sensors[static_cast<std::size_t>(k)].state;
        stale = stale && s == SensorState::stale;
        ok = ok && s == SensorState::ok;
      }
      emitted.push_back({host.monotonic_ns, r.epoch.host_time_ns, stale, ok});
    });
  }

  // NodeTraffic's host times are the true instants, on the clock that read kStart_ns at boot.
  static std::int64_t monotonic_of(std::int64_t true_ns) { return true_ns - (kStart_ns - kBoot_ns); }

  void run_timers_until(std::int64_t monotonic_limit_ns) {
    while (const std::optional<std::int64_t> d = pipeline.next_deadline_ns()) {
      const std::int64_t delay_ns = std::max<std::int64_t>(0, *d - clock.now_ns(host.read()));
      if (host.monotonic_ns + delay_ns > monotonic_limit_ns) break;
      host.monotonic_ns += delay_ns;
      const HostClockReading now = host.read();
      pipeline.set_wall_offset_ns(clock.wall_offset_ns(now));
      pipeline.advance(std::max(clock.now_ns(now), *d));
    }
    host.monotonic_ns = std::max(host.monotonic_ns, monotonic_limit_ns);
  }

  void rounds(std::int64_t from, std::int64_t to) {
    for (std::int64_t r = from; r < to; ++r) {
      for (drivers::ReceivedFrame f : traffic.round(r)) {
        run_timers_until(monotonic_of(f.host_time_ns));
        const HostClockReading now = host.read();
        f.host_time_ns = now.realtime_ns;  // SO_TIMESTAMPNS
        pipeline.set_wall_offset_ns(clock.wall_offset_ns(now));
        f.host_time_ns = clock.frame_time_ns(f.host_time_ns, now);
        pipeline.receive(f);
        last_frame_monotonic_ns = host.monotonic_ns;
      }
    }
  }
  std::int64_t monotonic_at(double seconds) const { return kBoot_ns + std::llround(seconds * 1e9); }
};

// From the last frame to the first epoch with every sensor stale, by the monotonic clock.
std::optional<std::int64_t> time_to_all_stale(const SimulatedLoop& loop, std::int64_t silent_from_ns) {
  for (const Emitted& e : loop.emitted) {
    if (e.monotonic_ns >= silent_from_ns && e.all_stale) return e.monotonic_ns - silent_from_ns;
  }
  return std::nullopt;
}

// Every sensor goes silent after 3 s of traffic; the wall clock steps by step_ns 5 ms after
// the last frame. Returns the loop after 3 s of silence.
std::unique_ptr<SimulatedLoop> silent_bus_with_step(std::int64_t step_ns) {
  auto run = std::make_unique<SimulatedLoop>();
  SimulatedLoop& loop = *run;
  loop.rounds(0, 300);
  for (int k = 1; k <= kNodeCount; ++k) loop.traffic.node(k).silent = true;
  loop.run_timers_until(loop.monotonic_at(3.005));
  loop.host.wall_minus_monotonic_ns += step_ns;
  loop.run_timers_until(loop.monotonic_at(6.0));
  return run;
}

class SilentBusStep : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(SilentBusStep, NodesGoStaleAsSoonAsWithoutAStepAndHealthTimesFollowTheWallClock) {
  const std::int64_t step_ns = GetParam();
  const std::unique_ptr<SimulatedLoop> reference_run = silent_bus_with_step(0);
  const std::unique_ptr<SimulatedLoop> stepped_run = silent_bus_with_step(step_ns);
  const SimulatedLoop& reference = *reference_run;
  const SimulatedLoop& stepped = *stepped_run;
  const std::int64_t last_frame_ns = reference.last_frame_monotonic_ns;
  ASSERT_EQ(stepped.last_frame_monotonic_ns, last_frame_ns);

  const std::optional<std::int64_t> unstepped = time_to_all_stale(reference, last_frame_ns);
  const std::optional<std::int64_t> after_step = time_to_all_stale(stepped, last_frame_ns);
  ASSERT_TRUE(unstepped.has_value());
  ASSERT_TRUE(after_step.has_value()) << "no all-stale epoch in 3 s of silence after a step of " << step_ns << " ns";
  EXPECT_LT(*unstepped, 1'000'000'000);
  EXPECT_EQ(*after_step, *unstepped);

  // Epochs keep coming, one per period, each within the latency budget of its deadline:
  // neither held back (a backward step) nor bunched up (a forward one).
  std::size_t silent_epochs = 0;
  for (std::size_t i = 1; i < stepped.emitted.size(); ++i) {
    const Emitted& e = stepped.emitted[i];
    ASSERT_EQ(e.epoch_ns - stepped.emitted[i - 1].epoch_ns, stepped.traffic.period_ns()) << "epoch " << i;
    const std::int64_t lag_ns = stepped.clock.now_ns({0, e.monotonic_ns}) - e.epoch_ns;
    ASSERT_LE(lag_ns, 50'000'000) << "epoch " << i << " emitted " << lag_ns << " ns after its time";
    if (e.monotonic_ns > last_frame_ns) ++silent_epochs;
  }
  EXPECT_GE(silent_epochs, 295U);
  EXPECT_LE(silent_epochs, 300U);

  // HEALTH's time is the epoch's on the wall clock, which has moved by the step.
  const nlohmann::json health = daemon::health_object(stepped.pipeline);
  EXPECT_EQ(health["time"], replay::iso_time_string(stepped.emitted.back().epoch_ns + step_ns));
  for (const auto& s : health["sensors"]) EXPECT_EQ(s["state"], "stale") << s.dump();
}

INSTANTIATE_TEST_SUITE_P(WallClock, SilentBusStep,
                         ::testing::Values(std::int64_t{-3600'000'000'000}, std::int64_t{-30'000'000'000},
                                           std::int64_t{-1'000'000'000}, std::int64_t{1'000'000'000},
                                           std::int64_t{30'000'000'000}, std::int64_t{3600'000'000'000}));

class BusyBusStep : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(BusyBusStep, EverySensorStaysOkAndNoNodeClockSteps) {
  const std::int64_t step_ns = GetParam();
  SimulatedLoop loop;
  loop.rounds(0, 300);
  loop.host.wall_minus_monotonic_ns += step_ns;  // between two rounds, frames in flight
  const std::size_t before = loop.emitted.size();
  loop.rounds(300, 600);

  ASSERT_GT(loop.emitted.size(), before + 290);
  for (std::size_t i = before; i < loop.emitted.size(); ++i) {
    ASSERT_TRUE(loop.emitted[i].all_ok) << "epoch " << i << " after a step of " << step_ns << " ns";
    ASSERT_EQ(loop.emitted[i].epoch_ns - loop.emitted[i - 1].epoch_ns, loop.traffic.period_ns()) << "epoch " << i;
  }
  for (int k = 1; k <= kNodeCount; ++k) {
    const drivers::alignment::NodeAlignmentStats s = loop.pipeline.aligner().node_stats(k);
    EXPECT_EQ(s.clock_steps, 0U) << "node " << k;
    EXPECT_EQ(s.late, 0U) << "node " << k;
  }
  EXPECT_EQ(loop.pipeline.aligner().stats().epochs_skipped, 0U);
  EXPECT_EQ(loop.pipeline.aligner().stats().grid_resyncs, 0U);
  const nlohmann::json health = daemon::health_object(loop.pipeline);
  EXPECT_EQ(health["time"], replay::iso_time_string(loop.emitted.back().epoch_ns + step_ns));
}

INSTANTIATE_TEST_SUITE_P(WallClock, BusyBusStep,
                         ::testing::Values(std::int64_t{-30'000'000'000}, std::int64_t{-1'000'000'000},
                                           std::int64_t{1'000'000'000}, std::int64_t{30'000'000'000}));

TEST(ScheduleClock, ReadsTheWallClockAtTheStartAndNeverStepsAfter) {
  ScheduleClock clock({kStart_ns, kBoot_ns});
  EXPECT_EQ(clock.now_ns({kStart_ns + 10, kBoot_ns + 10}), kStart_ns + 10);
  EXPECT_EQ(clock.wall_offset_ns({kStart_ns + 10, kBoot_ns + 10}), 0);
  // Stepped back an hour: the schedule goes on, the offset says by how much.
  const HostClockReading back{kStart_ns - 3'600'000'000'000 + 20, kBoot_ns + 20};
  EXPECT_EQ(clock.now_ns(back), kStart_ns + 20);
  EXPECT_EQ(clock.wall_offset_ns(back), -3'600'000'000'000);
}

TEST(ScheduleClock, AFrameKeepsItsAgeHoweverOld) {
  ScheduleClock clock({kStart_ns, kBoot_ns});
  const HostClockReading now{kStart_ns + 10'000'000'000, kBoot_ns + 10'000'000'000};
  // Queued 2 ms in the socket; 3 s behind a stalled loop (a loaded guest): both as they were.
  EXPECT_EQ(clock.frame_time_ns(now.realtime_ns - 2'000'000, now), kStart_ns + 9'998'000'000);
  EXPECT_EQ(clock.frame_time_ns(now.realtime_ns - 3'000'000'000, now), kStart_ns + 7'000'000'000);
  // A source's stamp from the future is placed at the read.
  EXPECT_EQ(clock.frame_time_ns(now.realtime_ns + 5'000'000, now), clock.now_ns(now));
}

TEST(ScheduleClock, AFrameStampedBeforeAForwardStepAndReadAfterKeepsItsTime) {
  ScheduleClock clock({kStart_ns, kBoot_ns});
  const HostClockReading before{kStart_ns + 1'000'000'000, kBoot_ns + 1'000'000'000};
  clock.observe(before);
  const std::int64_t stamp = before.realtime_ns + 500'000;  // 0.5 ms after the last reading
  const HostClockReading after{before.realtime_ns + 30'000'000'000 + 1'000'000, before.monotonic_ns + 1'000'000};
  EXPECT_EQ(clock.frame_time_ns(stamp, after), kStart_ns + 1'000'500'000);
  // One stamped after the step: its own time.
  EXPECT_EQ(clock.frame_time_ns(after.realtime_ns - 100'000, after), clock.now_ns(after) - 100'000);
}

TEST(ScheduleClock, AFrameStampedBeforeABackwardStepAndReadAfterKeepsItsTime) {
  ScheduleClock clock({kStart_ns, kBoot_ns});
  const HostClockReading before{kStart_ns + 1'000'000'000, kBoot_ns + 1'000'000'000};
  clock.observe(before);
  const HostClockReading after{before.realtime_ns - 30'000'000'000 + 1'000'000, before.monotonic_ns + 1'000'000};
  // Just before the step: it maps to 30 s ahead, so it was stamped before it: its own time.
  EXPECT_EQ(clock.frame_time_ns(before.realtime_ns + 500'000, after), kStart_ns + 1'000'500'000);
  // A second of backlog in the socket at the step keeps its times, not bunched up at the read.
  EXPECT_EQ(clock.frame_time_ns(before.realtime_ns - 900'000'000, after), kStart_ns + 100'000'000);
  // Queued for longer than the step is large (2 s before a 1 s step back) keeps its time.
  ScheduleClock small({kStart_ns, kBoot_ns});
  small.observe(before);
  const HostClockReading after_1s{before.realtime_ns - 1'000'000'000 + 1'000'000, before.monotonic_ns + 1'000'000};
  EXPECT_EQ(small.frame_time_ns(before.realtime_ns - 2'000'000'000, after_1s), kStart_ns - 1'000'000'000);
  // Stamps at either end of time (a virtual source's record) do not overflow.
  EXPECT_EQ(clock.frame_time_ns(std::numeric_limits<std::int64_t>::max(), after), clock.now_ns(after));
  EXPECT_LE(clock.frame_time_ns(std::numeric_limits<std::int64_t>::min(), after), clock.now_ns(after));
}

// The live loop's clocks as read_clock_pair reads them, on a host that can preempt the reader
// after any one clock read (an emulated CPU, a busy host) and step the wall clock meanwhile:
// while the reader is off the CPU the bus goes on, and the kernel stamps a frame then.
struct PreemptibleClocks {
  std::int64_t monotonic_ns = kBoot_ns + 1'000'000'000;
  std::int64_t wall_minus_monotonic_ns = kStart_ns - kBoot_ns;
  int reads = 0;
  int preempt_after_read = 0;  // 0: never
  std::int64_t preempted_for_ns = 5'000'000;
  std::int64_t step_ns = 0;              // of the wall clock, while preempted
  std::optional<std::int64_t> stamp_ns;  // the frame stamped while preempted (wall clock)
  std::int64_t stamp_true_ns = 0;        // its true instant, on the schedule clock
  std::int64_t schedule_of(std::int64_t monotonic) const { return monotonic + kStart_ns - kBoot_ns; }

  void after_read() {
    if (++reads != preempt_after_read) return;
    monotonic_ns += preempted_for_ns / 2;
    wall_minus_monotonic_ns += step_ns;
    monotonic_ns += 100'000;
    stamp_ns = monotonic_ns + wall_minus_monotonic_ns;
    stamp_true_ns = schedule_of(monotonic_ns);
    monotonic_ns += preempted_for_ns / 2;
  }
  HostClockReading read() {
    auto monotonic = [this] {
      const std::int64_t v = monotonic_ns;
      after_read();
      return v;
    };
    auto realtime = [this] {
      const std::int64_t v = monotonic_ns + wall_minus_monotonic_ns;
      after_read();
      return v;
    };
    HostClockReading r = daemon::read_clock_pair(monotonic, realtime);
    monotonic_ns += 20'000;  // the loop's work between readings
    return r;
  }
};

// The guest's failure (system_daemon step 70-clock-step, 1 node clock step in some loaded runs):
// `date -s` ran while rimud was preempted inside a reading of the two clocks, the player
// went on sending, and the next frame's reading found the step. Each frame must still be
// placed at its own instant: 2 h early is a node clock step (the model's step back is 10 ms).
class StepInsideAReading : public ::testing::TestWithParam<std::tuple<int, std::int64_t>> {};

TEST_P(StepInsideAReading, AFrameStampedWhileTheReaderWasPreemptedKeepsItsTime) {
  const auto [preempt_after_read, step_ns] = GetParam();
  PreemptibleClocks host;
  ScheduleClock clock(host.read());
  host.preempt_after_read = host.reads + preempt_after_read;
  host.step_ns = step_ns;
  clock.observe(host.read());  // the reading the step fell inside (an epoch's deadline, say)
  ASSERT_TRUE(host.stamp_ns.has_value());
  const HostClockReading next = host.read();  // the frame's, once it is read
  EXPECT_NEAR(static_cast<double>(clock.frame_time_ns(*host.stamp_ns, next)), static_cast<double>(host.stamp_true_ns),
              100'000.0);
  // And a frame stamped after that reading: its own time too.
  const std::int64_t later_true = host.schedule_of(host.monotonic_ns);
  const std::int64_t later_stamp = host.monotonic_ns + host.wall_minus_monotonic_ns;
  EXPECT_NEAR(static_cast<double>(clock.frame_time_ns(later_stamp, host.read())), static_cast<double>(later_true),
              100'000.0);
}

// After the first, second or third of a reading's three clock reads; 2 h back and forward.
INSTANTIATE_TEST_SUITE_P(ScheduleClock, StepInsideAReading,
                         ::testing::Combine(::testing::Values(1, 2, 3),
                                            ::testing::Values(std::int64_t{-7'200'000'000'000},
                                                              std::int64_t{7'200'000'000'000})));

// A reader preempted between its two reads sees the wall clock moved by as long as it was
// off the CPU: no step, but read as one it took the place of the step before it and the
// socket's backlog from before that step was then mapped with the wrong offset.
TEST(ScheduleClock, APreemptedReadingIsNoStepAndTheBacklogOfAStepKeepsItsTimes) {
  PreemptibleClocks host;
  ScheduleClock clock(host.read());
  const std::int64_t backlog_true = host.schedule_of(host.monotonic_ns);
  const std::int64_t backlog_stamp = host.monotonic_ns + host.wall_minus_monotonic_ns;
  host.monotonic_ns += 1'000'000;
  host.wall_minus_monotonic_ns += 7'200'000'000'000;  // 2 h forward, between two readings
  clock.observe(host.read());
  for (int after : {1, 2}) {  // preempted after the first read, then after the second
    host.preempt_after_read = host.reads + after;
    clock.observe(host.read());
  }
  EXPECT_NEAR(static_cast<double>(clock.wall_offset_ns(host.read())), 7'200'000'000'000.0, 100'000.0);
  EXPECT_NEAR(static_cast<double>(clock.frame_time_ns(backlog_stamp, host.read())), static_cast<double>(backlog_true),
              100'000.0);
}

TEST(ScheduleClock, ReadsThePairAgainWhenItWasSplitAndKeepsTheTightest) {
  PreemptibleClocks host;
  host.preempt_after_read = 1;
  const HostClockReading r = host.read();
  EXPECT_EQ(host.reads, 6);  // the split pair and one more
  EXPECT_EQ(r.realtime_ns - r.monotonic_ns, host.wall_minus_monotonic_ns);
  // Preempted every time: the tightest of four attempts, never a loop without end.
  int reads = 0;
  std::int64_t mono = 0;
  const HostClockReading worst = daemon::read_clock_pair(
      [&] {
        ++reads;
        return mono += 2'000'000;
      },
      [&] {
        ++reads;
        return mono;
      });
  EXPECT_EQ(reads, 12);
  EXPECT_EQ(worst.monotonic_ns, 2'000'000);  // the first, as tight as any
  EXPECT_EQ(worst.realtime_ns, worst.monotonic_ns);
}

TEST(ScheduleClock, NtpSlewIsNoStep) {
  ScheduleClock clock({kStart_ns, kBoot_ns});
  // 500 ppm for 1 s between readings: 0.5 ms, under the threshold.
  const HostClockReading r{kStart_ns + 1'000'000'000 + 500'000, kBoot_ns + 1'000'000'000};
  clock.observe(r);
  EXPECT_EQ(clock.wall_offset_ns(r), 500'000);
  // A frame from before the reading maps with the current offset (no step to look behind).
  EXPECT_EQ(clock.frame_time_ns(r.realtime_ns - 10'000'000, r), clock.now_ns(r) - 10'000'000);
}

}  // namespace
}  // namespace rimu::robustness
