// EpochAligner end to end on simulated nodes: values against the true signal, and every
// state and counter the health engine and STATS rely on.

#include "drivers/alignment/epoch_aligner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "tests/alignment/simulated_nodes.hpp"

namespace rimu::drivers::alignment {
namespace {

constexpr std::int64_t kAlignerStart_ns = 1'700'000'000'000'000'000;
constexpr std::int64_t kMs_ns = 1'000'000;
constexpr std::int64_t kNsPerSecond = 1'000'000'000;

std::int64_t at(double seconds) { return kAlignerStart_ns + static_cast<std::int64_t>(seconds * 1e9); }

AlignerConfig config_for(double rate_hz, double epoch_rate_hz = 0.0) {
  AlignerConfig c;
  c.sample_rate_hz = rate_hz;
  c.epoch_rate_hz = epoch_rate_hz > 0.0 ? epoch_rate_hz : rate_hz;
  return c;
}

using EpochCheck = std::function<void(const AlignedEpoch&, std::int64_t now_ns)>;

// Pushes the bus's frames in receive order until `end_ns`, polling with each frame's receive
// time as "now" (what replay does), and hands every epoch to `check`.
// `edit` may alter, hold back or repeat frames before they reach the aligner.
struct Rig {
  test::SimulatedBus bus;
  EpochAligner aligner;
  std::int64_t now_ns = 0;

  Rig(double rate_hz, std::uint64_t seed, test::LatencyModel latency = {}, double wander_ppm = 0.0,
      double epoch_rate_hz = 0.0)
      : bus(nodes(seed, wander_ppm), rate_hz, latency, seed * 104729 + 3, kAlignerStart_ns),
        aligner(config_for(rate_hz, epoch_rate_hz)) {}

  static std::vector<test::SimulatedNodeSpec> nodes(std::uint64_t seed, double wander_ppm) {
    auto specs = test::SimulatedBus::random_nodes(7, seed);
    for (auto& s : specs) s.drift_wander_ppm = wander_ppm;
    return specs;
  }

  void deliver(const NodeSample& s, const EpochCheck& check) {
    now_ns = s.host_time_ns;
    aligner.push(s);
    aligner.poll(now_ns, [&](const AlignedEpoch& e) { check(e, now_ns); });
  }

  void run_until(std::int64_t end_ns, const EpochCheck& check,
                 const std::function<void(test::SimulatedSample&, Rig&)>& edit = {}) {
    for (;;) {
      test::SimulatedSample s = bus.next();
      if (s.sample.host_time_ns > end_ns) break;
      if (edit) {
        edit(s, *this);
      } else {
        deliver(s.sample, check);
      }
    }
  }

  // The linear-interpolation error bound at one node: h^2/8 max|f''| for samples h apart
  // (a period, stretched by up to 100 ppm), plus the timing error times max|f'|, plus the
  // 1e-6 m/s^2 wire quantisation.
  double value_bound(int node, double timing_error_s) const {
    const double h = 1.0001 / aligner.config().sample_rate_hz;
    return h * h / 8.0 * bus.max_abs_second_derivative(node) + timing_error_s * bus.max_abs_derivative(node) + 2e-6;
  }
};

struct ValueErrors {
  std::size_t checked = 0;
  std::size_t over_bound = 0;
  double worst_ratio = 0.0;  // error / bound
  double sum_sq = 0.0;
  void add(double err, double bound) {
    ++checked;
    if (std::abs(err) > bound) ++over_bound;
    worst_ratio = std::max(worst_ratio, std::abs(err) / bound);
    sum_sq += err * err;
  }
  double rms() const { return checked == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(checked)); }
};

// Timing error bounds from node_clock_test's measurements (worst single sample seen 2 s and
// 10 s after a node's first sample: 405 us and 129 us), with margin.
constexpr double kTimingErrorAfter2s_s = 500e-6;
constexpr double kTimingErrorAfter10s_s = 200e-6;

void check_values_against_truth(double rate_hz, std::uint64_t seed, double seconds, double epoch_rate_hz = 0.0) {
  Rig rig(rate_hz, seed, {}, 0.0, epoch_rate_hz);
  ValueErrors after2, after10;
  std::size_t fresh = 0, total = 0;
  rig.run_until(at(seconds), [&](const AlignedEpoch& e, std::int64_t) {
    if (e.host_time_ns < at(2.1)) return;
    for (int k = 1; k <= e.node_count; ++k) {
      const NodeEpoch& n = e.nodes[static_cast<std::size_t>(k - 1)];
      ++total;
      if (n.state != NodeEpochState::kFresh) continue;
      ++fresh;
      ASSERT_TRUE(n.has_value);
      const double err = n.specific_force_mps2 - rig.bus.true_value(k, e.host_time_ns);
      after2.add(err, rig.value_bound(k, kTimingErrorAfter2s_s));
      if (e.host_time_ns >= at(10.1)) after10.add(err, rig.value_bound(k, kTimingErrorAfter10s_s));
    }
  });
  std::printf(
      "%.0f Hz: %zu node-epochs checked, rms error %.2e m/s^2, worst error/bound %.2f "
      "(after 10 s: %.2f), fresh %.2f %%\n",
      rate_hz, after2.checked, after2.rms(), after2.worst_ratio, after10.worst_ratio,
      100.0 * static_cast<double>(fresh) / static_cast<double>(total));
  EXPECT_EQ(after2.over_bound, 0U);
  EXPECT_EQ(after10.over_bound, 0U);
  EXPECT_GT(after10.checked, 0U);
  // Nothing was lost or delayed past the budget on purpose; only the simulated 1 % of
  // frames delayed up to 30 ms more miss the 20 ms budget.
  EXPECT_GT(static_cast<double>(fresh), 0.97 * static_cast<double>(total));
}

TEST(EpochAligner, InterpolatesTheSignalWithinTheBoundAt100Hz) { check_values_against_truth(100.0, 1, 20.0); }
TEST(EpochAligner, InterpolatesTheSignalWithinTheBoundAt1kHz) { check_values_against_truth(1000.0, 2, 12.0); }
TEST(EpochAligner, EpochRateMayDifferFromTheSampleRate) {
  check_values_against_truth(1000.0, 15, 12.0, 100.0);  // 100 Hz epochs from 1 kHz nodes
  check_values_against_truth(100.0, 16, 12.0, 250.0);   // 250 Hz epochs from 100 Hz nodes
}

TEST(EpochAligner, CrossesThe24BitWrapWithoutIncident) {
  Rig rig(100.0, 3);
  rig.run_until(at(20.0), [](const AlignedEpoch&, std::int64_t) {});  // every node wraps once in 16.8 s
  for (int k = 1; k <= 7; ++k) {
    const NodeAlignmentStats s = rig.aligner.node_stats(k);
    EXPECT_EQ(s.reboots, 0U) << "node " << k;
    EXPECT_EQ(s.lost, 0U) << "node " << k;
    EXPECT_EQ(s.sequence_errors, 0U) << "node " << k;
    EXPECT_EQ(s.clock_steps, 0U) << "node " << k;
    EXPECT_GT(s.samples, 1990U) << "node " << k;
  }
}

std::size_t count_state(const std::vector<NodeEpoch>& v, NodeEpochState state, std::uint8_t flag = 0) {
  std::size_t n = 0;
  for (const NodeEpoch& e : v) n += (e.state == state && (flag == 0 || (e.flags & flag) != 0)) ? 1 : 0;
  return n;
}

// Node `node`'s epochs with host time in [from_ns, to_ns).
struct NodeTrace {
  int node;
  std::int64_t from_ns, to_ns;
  std::vector<NodeEpoch> epochs;
  std::vector<std::int64_t> times_ns, emitted_at_ns;
  void operator()(const AlignedEpoch& e, std::int64_t now_ns) {
    if (e.host_time_ns < from_ns || e.host_time_ns >= to_ns) return;
    epochs.push_back(e.nodes[static_cast<std::size_t>(node - 1)]);
    times_ns.push_back(e.host_time_ns);
    emitted_at_ns.push_back(now_ns);
  }
};

TEST(EpochAligner, CounterGapsBecomeMissingEpochs) {
  Rig rig(1000.0, 4);
  rig.bus.lose(3, at(5.0), at(5.005));  // five samples: a 6 ms hole between the brackets
  NodeTrace gap{3, at(4.99), at(5.02), {}, {}, {}};
  NodeTrace after{3, at(5.02), at(6.0), {}, {}, {}};
  rig.run_until(at(6.0), [&](const AlignedEpoch& e, std::int64_t now) {
    gap(e, now);
    after(e, now);
  });
  EXPECT_EQ(rig.aligner.node_stats(3).lost, 5U);
  const std::size_t missing = count_state(gap.epochs, NodeEpochState::kMissing, kEpochLostSamples);
  EXPECT_GE(missing, 5U);
  EXPECT_LE(missing, 6U);
  EXPECT_EQ(count_state(gap.epochs, NodeEpochState::kFresh) + missing, gap.epochs.size());
  EXPECT_EQ(count_state(after.epochs, NodeEpochState::kMissing, kEpochLostSamples), 0U);
}

TEST(EpochAligner, LongGapCountsEveryLostSampleAndNeverInterpolatesAcrossIt) {
  Rig rig(100.0, 5);
  rig.bus.lose(2, at(5.0), at(5.2));  // 20 samples: more than the 4-bit counter can tell
  NodeTrace gap{2, at(5.0), at(5.19), {}, {}, {}};
  rig.run_until(at(7.0), [&](const AlignedEpoch& e, std::int64_t now) { gap(e, now); });
  EXPECT_EQ(rig.aligner.node_stats(2).lost, 20U);
  EXPECT_EQ(count_state(gap.epochs, NodeEpochState::kFresh), 0U);
  // In real time the hole is seen as it happens: late for up to 3 periods, then stale.
  EXPECT_GE(count_state(gap.epochs, NodeEpochState::kStale), 15U);
}

TEST(EpochAligner, StaleAfterThreePeriods) {
  Rig rig(100.0, 6);
  rig.bus.stop(5, at(4.0));
  NodeTrace t{5, at(3.9), at(5.0), {}, {}, {}};
  rig.run_until(at(5.0), [&](const AlignedEpoch& e, std::int64_t now) { t(e, now); });
  // fresh ... fresh, missing (late) while the last sample is within 3 periods, then stale.
  std::size_t i = 0;
  while (i < t.epochs.size() && t.epochs[i].state == NodeEpochState::kFresh) ++i;
  std::size_t late = 0;
  while (i < t.epochs.size() && t.epochs[i].state == NodeEpochState::kMissing) {
    EXPECT_NE(t.epochs[i].flags & kEpochLate, 0);
    ++late, ++i;
  }
  EXPECT_GE(late, 2U);
  EXPECT_LE(late, 4U);
  ASSERT_LT(i, t.epochs.size());
  for (; i < t.epochs.size(); ++i) EXPECT_EQ(t.epochs[i].state, NodeEpochState::kStale);
  EXPECT_GT(rig.aligner.node_stats(5).stale_epochs, 90U);
}

TEST(EpochAligner, LateNodeIsMissingPastTheBudgetAndEpochsWaitNoLonger) {
  Rig rig(100.0, 7);
  // 25 ms more: past the 20 ms budget, yet within the 30 ms stale window (3 periods), so
  // the node is "missing (late)", not stale.
  rig.bus.delay(6, at(5.0), at(5.5), 25 * kMs_ns);
  NodeTrace delayed{6, at(5.05), at(5.5), {}, {}, {}};
  NodeTrace normal{6, at(3.0), at(4.5), {}, {}, {}};
  rig.run_until(at(6.0), [&](const AlignedEpoch& e, std::int64_t now) {
    delayed(e, now);
    normal(e, now);
  });
  EXPECT_EQ(count_state(delayed.epochs, NodeEpochState::kFresh), 0U);
  EXPECT_EQ(count_state(delayed.epochs, NodeEpochState::kMissing, kEpochLate), delayed.epochs.size());
  EXPECT_GE(rig.aligner.node_stats(6).late, 44U);
  // An epoch goes out once its deadline passes: at the first frame after it here, since
  // "now" only advances with frames (seven nodes every 10 ms: a frame every few ms).
  const std::int64_t budget = rig.aligner.config().latency_budget_ns;
  for (std::size_t i = 0; i < delayed.epochs.size(); ++i) {
    EXPECT_GE(delayed.emitted_at_ns[i], delayed.times_ns[i] + budget);
    EXPECT_LE(delayed.emitted_at_ns[i], delayed.times_ns[i] + budget + 10 * kMs_ns);
  }
  // Without a late node an epoch goes out as soon as every node has a sample after it: the
  // last node's next sample is up to a period away, plus its latency, so mostly before the
  // deadline.
  std::int64_t sum_wait = 0;
  std::size_t early = 0;
  for (std::size_t i = 0; i < normal.epochs.size(); ++i) {
    sum_wait += normal.emitted_at_ns[i] - normal.times_ns[i];
    early += normal.emitted_at_ns[i] < normal.times_ns[i] + budget ? 1U : 0U;
  }
  EXPECT_LT(sum_wait / static_cast<std::int64_t>(normal.epochs.size()), budget * 8 / 10);
  EXPECT_GT(early, normal.epochs.size() / 2);
}

TEST(EpochAligner, RebootedNodeIsCountedAndReconverges) {
  Rig rig(100.0, 8);
  rig.bus.reboot(4, at(5.0), 150 * kMs_ns, 2'000);  // clock restarts at 2 ms, counter carries on
  ValueErrors after_reconverge;
  std::size_t not_fresh_around = 0;
  rig.run_until(at(12.0), [&](const AlignedEpoch& e, std::int64_t) {
    const NodeEpoch& n = e.nodes[3];
    if (e.host_time_ns > at(5.01) && e.host_time_ns < at(5.15)) not_fresh_around += n.state != NodeEpochState::kFresh;
    if (e.host_time_ns > at(7.3) && n.state == NodeEpochState::kFresh) {
      after_reconverge.add(n.specific_force_mps2 - rig.bus.true_value(4, e.host_time_ns),
                           rig.value_bound(4, kTimingErrorAfter2s_s));
    }
  });
  const NodeAlignmentStats s = rig.aligner.node_stats(4);
  EXPECT_EQ(s.reboots, 1U);
  EXPECT_EQ(s.lost, 0U);
  EXPECT_TRUE(s.clock_settled);
  EXPECT_GE(not_fresh_around, 13U);  // the 150 ms boot: nothing to interpolate
  EXPECT_GT(after_reconverge.checked, 400U);
  EXPECT_EQ(after_reconverge.over_bound, 0U);
  for (int k : {1, 2, 3, 5, 6, 7}) EXPECT_EQ(rig.aligner.node_stats(k).reboots, 0U);
}

TEST(EpochAligner, DuplicatesAndOutOfOrderFramesAreCountedAndDropped) {
  Rig rig(100.0, 9);
  std::size_t duplicated = 0, swapped = 0;
  std::optional<test::SimulatedSample> held;
  int seen_node1 = 0, seen_node4 = 0;
  const auto edit = [&](test::SimulatedSample& s, Rig& r) {
    const auto check = [](const AlignedEpoch&, std::int64_t) {};
    if (s.sample.node == 1 && ++seen_node1 % 50 == 0) {
      r.deliver(s.sample, check);
      NodeSample again = s.sample;
      again.host_time_ns += 1000;  // the same frame once more, a microsecond later
      r.deliver(again, check);
      ++duplicated;
      return;
    }
    if (s.sample.node == 4) {
      if (held) {  // deliver this one first, then the older one it overtook
        r.deliver(s.sample, check);
        NodeSample late = held->sample;
        late.host_time_ns = s.sample.host_time_ns + 1000;
        r.deliver(late, check);
        held.reset();
        ++swapped;
        return;
      }
      if (++seen_node4 % 100 == 0) {
        held = s;
        return;
      }
    }
    r.deliver(s.sample, check);
  };
  rig.run_until(
      at(10.0), [](const AlignedEpoch&, std::int64_t) {}, edit);
  EXPECT_GT(duplicated, 15U);
  EXPECT_GT(swapped, 8U);
  EXPECT_EQ(rig.aligner.node_stats(1).duplicates, duplicated);
  EXPECT_EQ(rig.aligner.node_stats(1).lost, 0U);
  EXPECT_EQ(rig.aligner.node_stats(4).out_of_order, swapped);
  // The late frame was counted lost when its successor overtook it, and un-counted on arrival.
  EXPECT_EQ(rig.aligner.node_stats(4).lost, 0U);
  EXPECT_EQ(rig.aligner.node_stats(4).duplicates, 0U);
}

TEST(EpochAligner, InvalidSamplesAndStatusFlagsAreCarriedNotBlamed) {
  Rig rig(100.0, 10);
  rig.bus.mark_invalid(2, at(4.0), at(4.5));
  rig.bus.set_status(3, kNodeSaturated | kNodeOverTemperature, at(4.0), at(4.5));
  NodeTrace two{2, at(4.05), at(4.45), {}, {}, {}};
  NodeTrace three{3, at(4.05), at(4.45), {}, {}, {}};
  rig.run_until(at(5.0), [&](const AlignedEpoch& e, std::int64_t now) {
    two(e, now);
    three(e, now);
  });
  ASSERT_FALSE(two.epochs.empty());
  std::size_t invalid2 = 0, invalid3 = 0;
  for (const NodeEpoch& n : two.epochs) {
    if (n.state != NodeEpochState::kInvalid) continue;
    ++invalid2;
    EXPECT_NE(n.flags & kEpochNoValue, 0);
    EXPECT_FALSE(n.has_value);
  }
  for (const NodeEpoch& n : three.epochs) {
    if (n.state != NodeEpochState::kInvalid) continue;
    ++invalid3;
    EXPECT_EQ(n.flags & kEpochStatusFlags, kEpochSaturated | kEpochOverTemperature);
    EXPECT_TRUE(n.has_value);  // a saturated reading is still a reading
  }
  EXPECT_GE(invalid2, two.epochs.size() - 2);  // the rest: late past the budget
  EXPECT_GE(invalid3, three.epochs.size() - 2);
  EXPECT_EQ(rig.aligner.node_stats(2).invalid_samples, 50U);
  EXPECT_EQ(rig.aligner.node_stats(3).flagged_samples, 50U);
}

TEST(EpochAligner, FollowsDriftOverTenMinutes) {
  Rig rig(100.0, 11, {}, 10.0);
  ValueErrors late_errors;
  std::size_t fresh = 0, total = 0;
  rig.run_until(at(600.0), [&](const AlignedEpoch& e, std::int64_t) {
    if (e.host_time_ns < at(10.0)) return;
    for (int k = 1; k <= 7; ++k) {
      const NodeEpoch& n = e.nodes[static_cast<std::size_t>(k - 1)];
      ++total;
      if (n.state != NodeEpochState::kFresh) continue;
      ++fresh;
      late_errors.add(n.specific_force_mps2 - rig.bus.true_value(k, e.host_time_ns),
                      rig.value_bound(k, kTimingErrorAfter10s_s));
    }
  });
  std::printf("10 min: %zu node-epochs, rms error %.2e m/s^2, worst error/bound %.2f, fresh %.2f %%\n",
              late_errors.checked, late_errors.rms(), late_errors.worst_ratio,
              100.0 * static_cast<double>(fresh) / static_cast<double>(total));
  EXPECT_EQ(late_errors.over_bound, 0U);
  EXPECT_GT(static_cast<double>(fresh), 0.97 * static_cast<double>(total));
  for (int k = 1; k <= 7; ++k) {
    EXPECT_EQ(rig.aligner.node_stats(k).reboots, 0U);
    EXPECT_EQ(rig.aligner.node_stats(k).clock_steps, 0U);
  }
}

TEST(EpochAligner, ReplayIsDeterministic) {
  const auto digest = [] {
    Rig rig(100.0, 12);
    std::uint64_t h = 1469598103934665603ULL;
    const auto mix = [&](std::uint64_t v) { h = (h ^ v) * 1099511628211ULL; };
    rig.run_until(at(6.0), [&](const AlignedEpoch& e, std::int64_t now) {
      mix(static_cast<std::uint64_t>(e.index));
      mix(static_cast<std::uint64_t>(now));
      for (int k = 0; k < e.node_count; ++k) {
        const NodeEpoch& n = e.nodes[static_cast<std::size_t>(k)];
        mix(static_cast<std::uint64_t>(n.state));
        mix(n.flags);
        mix(static_cast<std::uint64_t>(std::llround(n.specific_force_mps2 * 1e9)));
      }
    });
    return h;
  };
  EXPECT_EQ(digest(), digest());
}

TEST(EpochAligner, GridIsTheHostClockModuloThePeriod) {
  Rig rig(100.0, 13);
  std::int64_t previous = -1;
  std::size_t count = 0;
  rig.run_until(at(3.0), [&](const AlignedEpoch& e, std::int64_t) {
    EXPECT_EQ(e.host_time_ns, e.index * 10 * kMs_ns);
    if (previous >= 0) {
      EXPECT_EQ(e.index, previous + 1);
    }
    previous = e.index;
    ++count;
  });
  EXPECT_GT(count, 290U);
}

TEST(EpochAligner, UnknownNodesAreCounted) {
  EpochAligner aligner(config_for(100.0));
  NodeSample s;
  s.node = 9;
  s.host_time_ns = kAlignerStart_ns;
  EXPECT_EQ(aligner.push(s), PushOutcome::kUnknownNode);
  s.node = 0;
  EXPECT_EQ(aligner.push(s), PushOutcome::kUnknownNode);
  EXPECT_EQ(aligner.stats().unknown_node_samples, 2U);
  EXPECT_FALSE(aligner.started());
}

TEST(EpochAligner, BacklogIsSkippedAndAClockStepBackResyncsTheGrid) {
  Rig rig(100.0, 14);
  rig.run_until(at(3.0), [](const AlignedEpoch&, std::int64_t) {});
  const std::int64_t period = rig.aligner.epoch_period_ns();
  // An hour passes with nothing from the bus (or CLOCK_REALTIME stepped forward).
  std::size_t emitted = rig.aligner.poll(at(3.0) + 3600 * kNsPerSecond, [](const AlignedEpoch& e) {
    for (int k = 0; k < e.node_count; ++k)
      EXPECT_EQ(e.nodes[static_cast<std::size_t>(k)].state, NodeEpochState::kStale);
  });
  EXPECT_LE(emitted, static_cast<std::size_t>(rig.aligner.config().max_backlog_ns / period) + 1);
  EXPECT_GT(rig.aligner.stats().epochs_skipped, 359'000U);
  // Now the clock steps back by two hours: the grid follows instead of stalling, once the
  // clock has stayed back for the backlog's length (an old frame's time alone does not move it).
  const std::int64_t step_back = at(3.0) - 3600 * kNsPerSecond;
  EXPECT_EQ(rig.aligner.poll(step_back, [](const AlignedEpoch&) {}), 0U);
  EXPECT_EQ(rig.aligner.stats().grid_resyncs, 0U);
  const std::int64_t back = step_back + rig.aligner.config().max_backlog_ns;
  rig.aligner.poll(back, [](const AlignedEpoch&) {});
  EXPECT_EQ(rig.aligner.stats().grid_resyncs, 1U);
  EXPECT_LE(rig.aligner.next_epoch_index() * period, back + period);
  EXPECT_GE(rig.aligner.next_epoch_index() * period, back - rig.aligner.config().latency_budget_ns);
}

TEST(EpochAligner, ConfigErrorsNameTheKey) {
  AlignerConfig c;
  c.node_count = 17;
  EXPECT_NE(describe_config_error(c).find("node_count 17"), std::string::npos);
  c = {};
  c.sample_rate_hz = 5000.0;
  EXPECT_NE(describe_config_error(c).find("sample_rate_hz"), std::string::npos);
  c = {};
  c.latency_budget_ns = 5 * kNsPerSecond;
  EXPECT_NE(describe_config_error(c).find("latency_budget_ns"), std::string::npos);
  c = {};
  c.clock.window_bins = 1000;
  EXPECT_NE(describe_config_error(c).find("clock.window_bins"), std::string::npos);
  c = {};
  c.clock.prior_latency_scale_ns = 0.0;
  EXPECT_NE(describe_config_error(c).find("clock.prior_latency_scale_ns"), std::string::npos);
  c = {};
  c.stale_after_periods = 0;
  EXPECT_NE(describe_config_error(c).find("stale_after_periods"), std::string::npos);
  EXPECT_TRUE(describe_config_error(AlignerConfig{}).empty());
  c = {};
  c.epoch_rate_hz = 0.0;
  try {
    EpochAligner bad(c);
    ADD_FAILURE() << "constructed with epoch_rate_hz 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("epoch_rate_hz"), std::string::npos);
  }
}

// Every refusal names its setting as a type, so a caller (the daemon's loader) can point at it
// without reading the sentence; the EpochAligner throws exactly find_config_error's refusal.
TEST(EpochAligner, EveryConfigErrorCarriesItsSetting) {
  struct Spoiled {
    Setting setting;
    std::function<void(AlignerConfig&)> spoil;
  };
  const std::vector<Spoiled> cases = {
      {Setting::node_count, [](auto& c) { c.node_count = 0; }},
      {Setting::sample_rate_hz, [](auto& c) { c.sample_rate_hz = 5000.0; }},
      {Setting::epoch_rate_hz, [](auto& c) { c.epoch_rate_hz = 0.0; }},
      {Setting::latency_budget_ns, [](auto& c) { c.latency_budget_ns = -1; }},
      {Setting::latency_budget_ns, [](auto& c) { c.latency_budget_ns = 5 * kNsPerSecond; }},
      {Setting::stale_after_periods, [](auto& c) { c.stale_after_periods = 0; }},
      {Setting::max_backlog_ns, [](auto& c) { c.max_backlog_ns = c.latency_budget_ns - 1; }},
      {Setting::clock_min_receive_latency_ns, [](auto& c) { c.clock.min_receive_latency_ns = -1; }},
      {Setting::clock_bin_us, [](auto& c) { c.clock.bin_us = 999; }},
      {Setting::clock_prior_latency_scale_ns, [](auto& c) { c.clock.prior_latency_scale_ns = 0.0; }},
      {Setting::clock_window_bins, [](auto& c) { c.clock.window_bins = 1; }},
      {Setting::clock_max_drift_ppm, [](auto& c) { c.clock.max_drift_ppm = 10'000.0; }},
      {Setting::clock_settle_us, [](auto& c) { c.clock.settle_us = -1; }},
      {Setting::clock_step_back_ns, [](auto& c) { c.clock.step_back_ns = 0; }},
      {Setting::clock_step_forward_ns, [](auto& c) { c.clock.step_forward_ns = 0; }},
  };
  std::vector<bool> covered(kAllSettings.size(), false);
  for (const Spoiled& s : cases) {
    AlignerConfig c;
    s.spoil(c);
    const std::optional<ConfigurationError> error = find_config_error(c);
    ASSERT_TRUE(error.has_value()) << static_cast<int>(s.setting);
    EXPECT_EQ(error->setting(), s.setting) << error->what();
    EXPECT_EQ(describe_config_error(c), error->what());
    try {
      EpochAligner bad(c);
      ADD_FAILURE() << "constructed with " << error->what();
    } catch (const ConfigurationError& e) {
      EXPECT_EQ(e.setting(), s.setting) << e.what();
      EXPECT_STREQ(e.what(), error->what());
    }
    covered[static_cast<std::size_t>(s.setting)] = true;
  }
  for (const Setting s : kAllSettings) EXPECT_TRUE(covered[static_cast<std::size_t>(s)]) << static_cast<int>(s);
  EXPECT_FALSE(find_config_error(AlignerConfig{}).has_value());
}

}  // namespace
}  // namespace rimu::drivers::alignment

namespace rimu::drivers::alignment {
namespace {

// Whatever arrives, the aligner keeps going: random nodes, timestamps, counters, flags and
// host times that jump both ways (within CLOCK_REALTIME's plausible range), polled at random
// times. Run under the sanitizers this also proves no overflow or out-of-bounds on the way.
TEST(EpochAligner, SurvivesArbitraryInput) {
  std::mt19937_64 rng(2024);
  EpochAligner aligner(config_for(1000.0));
  std::int64_t host = kAlignerStart_ns;
  std::uint32_t raw = 0;
  std::uint8_t counter = 0;
  std::size_t epochs = 0;
  for (int i = 0; i < 100'000; ++i) {
    const std::uint64_t r = rng();
    NodeSample s;
    s.node = static_cast<int>(r % 19);  // some outside 1..7
    switch ((r >> 8) % 128) {           // a jump costs up to max_backlog_ns of epochs: keep them rare
      case 0: host += static_cast<std::int64_t>(rng() % (3600 * kNsPerSecond)); break;  // jump ahead
      case 1: host -= static_cast<std::int64_t>(rng() % (600 * kNsPerSecond)); break;   // jump back
      default: host += static_cast<std::int64_t>(rng() % (2 * kMs_ns)); break;
    }
    if ((r >> 16) % 4 == 0) {
      raw = static_cast<std::uint32_t>(rng());
    } else {
      raw += 1000;
    }
    counter = static_cast<std::uint8_t>((r >> 20) % 3 == 0 ? rng() : counter + 1U);
    s.host_time_ns = host;
    s.node_time_us = raw & 0xFFFFFF;
    s.counter = static_cast<std::uint8_t>(counter & 0x0F);
    s.status = static_cast<std::uint8_t>((r >> 24) & 0x0F);
    s.has_value = ((r >> 28) & 1U) != 0;
    s.specific_force_mps2 = static_cast<double>(static_cast<std::int32_t>(r >> 32)) * 1e-6;
    aligner.push(s);
    const std::int64_t now = host + static_cast<std::int64_t>(rng() % (50 * kMs_ns)) - 25 * kMs_ns;
    epochs += aligner.poll(now, [&](const AlignedEpoch& e) {
      for (int k = 0; k < e.node_count; ++k) {
        const NodeEpoch& n = e.nodes[static_cast<std::size_t>(k)];
        if (n.has_value) {
          ASSERT_TRUE(std::isfinite(n.specific_force_mps2));
        }
      }
    });
  }
  EXPECT_GT(epochs, 1000U);
  EXPECT_GT(aligner.stats().unknown_node_samples, 0U);
  for (int k = 1; k <= 7; ++k) {
    const NodeAlignmentStats s = aligner.node_stats(k);
    EXPECT_GT(s.samples + s.duplicates + s.out_of_order, 0U);
    if (s.clock_valid) {
      EXPECT_TRUE(std::isfinite(s.clock_drift_ppm));
    }
  }
}

}  // namespace
}  // namespace rimu::drivers::alignment
