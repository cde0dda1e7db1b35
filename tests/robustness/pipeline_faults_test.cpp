// The daemon's Pipeline (router -> aligner -> health engine) under two faults whose parts are
// tested one by one elsewhere, here end to end: every node going silent at once (the bus
// unplugged, the power to the cone gone), and node clocks drifting past the protocol's
// 100 ppm. docs/robustness.md, rows "all nodes silent" and "clock drifting past 100 ppm".

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/config/config_loader.hpp"
#include "daemon/json/health_json.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "drivers/alignment/node_clock.hpp"
#include "tests/robustness/node_traffic.hpp"

namespace rimu::robustness {
namespace {

using drivers::alignment::NodeEpochState;
using fdi::SensorState;

constexpr int kNodes = 7;
constexpr double kRate_hz = 100.0;

struct PipelineRun {
  daemon::Pipeline pipeline{daemon::embedded_default_config()};
  NodeTraffic traffic{kNodes, kRate_hz};
  std::vector<std::int64_t> epoch_times_ns;
  std::vector<fdi::HealthStatus> statuses;

  PipelineRun() {
    pipeline.set_epoch_listener([this](const daemon::EpochReport& r) {
      epoch_times_ns.push_back(r.epoch.host_time_ns);
      statuses.push_back(r.health);
    });
  }
  void rounds(std::int64_t from, std::int64_t to) {
    for (std::int64_t r = from; r < to; ++r) {
      for (const auto& f : traffic.round(r)) pipeline.receive(f);
    }
  }
  // What the live daemon's deadline timer does while no frame comes: advance to each
  // deadline in turn, up to `until_ns`.
  void deadlines_until(std::int64_t until_ns) {
    while (const auto d = pipeline.next_deadline_ns()) {
      if (*d > until_ns) break;
      pipeline.advance(*d);
    }
  }
  std::int64_t at(double seconds) const { return kStart_ns + std::llround(seconds * 1e9); }
};

TEST(AllNodesSilent, EverySensorGoesStaleNotFaultyEpochsKeepComingAndAllComeBack) {
  PipelineRun run;
  run.rounds(0, 300);  // 3 s of healthy traffic
  const fdi::HealthStatus& h = run.pipeline.health();
  for (int k = 0; k < kNodes; ++k) ASSERT_EQ(h.sensors[static_cast<std::size_t>(k)].state, SensorState::ok) << k;
  ASSERT_EQ(h.capability, fdi::FdiCapability::single_and_double);

  // Silence for 2 s: only the deadline timer drives the pipeline.
  for (int k = 1; k <= kNodes; ++k) run.traffic.node(k).silent = true;
  const std::size_t epochs_before = run.epoch_times_ns.size();
  run.deadlines_until(run.at(5.0));
  const std::size_t silent_epochs = run.epoch_times_ns.size() - epochs_before;
  // One epoch per period keeps coming, on time (deadline = epoch + 20 ms budget).
  EXPECT_GE(silent_epochs, 195U);
  EXPECT_LE(silent_epochs, 200U);
  EXPECT_GE(run.pipeline.health_changes(), 2U);  // the start, and the fall to stale

  const fdi::HealthStatus& silent = run.pipeline.health();
  for (int k = 0; k < kNodes; ++k) {
    const fdi::SensorHealth& s = silent.sensors[static_cast<std::size_t>(k)];
    EXPECT_EQ(s.state, SensorState::stale) << "sensor " << k + 1;
    EXPECT_EQ(s.reason, fdi::HealthReason::no_data) << "sensor " << k + 1;
    EXPECT_FALSE(s.in_use);
    EXPECT_EQ(s.isolations, 0U);
    EXPECT_EQ(s.confidence, 1.0) << "stale is observed, not inferred";
  }
  EXPECT_EQ(silent.capability, fdi::FdiCapability::none);
  EXPECT_FALSE(silent.specific_force_valid);
  EXPECT_EQ(silent.isolations_total, 0U);
  // Never blamed on the way: no epoch of the silence latched anyone.
  for (std::size_t i = epochs_before; i < run.statuses.size(); ++i) {
    for (int k = 0; k < kNodes; ++k) {
      ASSERT_NE(run.statuses[i].sensors[static_cast<std::size_t>(k)].state, SensorState::faulty) << "epoch " << i;
    }
  }
  // What a client is told: every sensor stale, no specific force.
  const nlohmann::json health = daemon::health_object(run.pipeline);
  for (const auto& s : health["sensors"]) EXPECT_EQ(s["state"], "stale") << s.dump();
  EXPECT_TRUE(health["specific_force"].is_null());

  // The nodes come back (their clocks ran on meanwhile).
  for (int k = 1; k <= kNodes; ++k) run.traffic.node(k).silent = false;
  run.rounds(500, 800);
  const fdi::HealthStatus& back = run.pipeline.health();
  for (int k = 0; k < kNodes; ++k) {
    EXPECT_EQ(back.sensors[static_cast<std::size_t>(k)].state, SensorState::ok) << "sensor " << k + 1;
  }
  EXPECT_EQ(back.capability, fdi::FdiCapability::single_and_double);
  EXPECT_TRUE(back.specific_force_valid);
  EXPECT_EQ(back.isolations_total, 0U);
  // The grid went on through the silence without a gap or a repeat.
  for (std::size_t i = 1; i < run.epoch_times_ns.size(); ++i) {
    ASSERT_EQ(run.epoch_times_ns[i] - run.epoch_times_ns[i - 1], run.traffic.period_ns()) << "epoch " << i;
  }
}

// protocol.md allows +/-100 ppm; the clock model follows up to kDefaultMaxDrift_ppm (200)
// and clamps beyond. Past either bound the node must never be blamed for its clock.
TEST(NodeClockDrift, PastTheProtocolsBoundIsFollowedToTheModelsLimitAndNeverBlamed) {
  PipelineRun run;
  run.traffic.node(2).drift_ppm = 150.0;    // past the protocol, within the model
  run.traffic.node(3).drift_ppm = 1000.0;   // fast, far past both
  run.traffic.node(5).drift_ppm = -1000.0;  // slow, far past both
  run.rounds(0, 3000);                      // 30 s

  const auto s2 = run.pipeline.aligner().node_stats(2);
  const auto s3 = run.pipeline.aligner().node_stats(3);
  const auto s5 = run.pipeline.aligner().node_stats(5);
  ASSERT_TRUE(s2.clock_valid && s3.clock_valid && s5.clock_valid);
  EXPECT_NEAR(s2.clock_drift_ppm, 150.0, 1.0);
  // Clamped: the estimate never leaves the model's range, whatever the node does.
  const double limit = drivers::alignment::kDefaultMaxDrift_ppm;
  EXPECT_GT(s3.clock_drift_ppm, 0.5 * limit);
  EXPECT_LE(s3.clock_drift_ppm, limit);
  EXPECT_LT(s5.clock_drift_ppm, -0.5 * limit);
  EXPECT_GE(s5.clock_drift_ppm, -limit);
  for (const drivers::alignment::NodeAlignmentStats& s : {s2, s3, s5}) {
    EXPECT_EQ(s.reboots, 0U);
    EXPECT_EQ(s.lost, 0U);
    EXPECT_EQ(s.duplicates + s.out_of_order, 0U);
  }
  // Epochs keep coming, one per period.
  EXPECT_GE(run.epoch_times_ns.size(), 2990U);
  // Never faulty or suspect for its clock; a value it cannot place in time is missing (and
  // the epoch says it was late), not wrong.
  for (const fdi::HealthStatus& h : run.statuses) {
    for (int k = 0; k < kNodes; ++k) {
      const SensorState st = h.sensors[static_cast<std::size_t>(k)].state;
      // settling while its clock model settles at the start: not judged, not blamed.
      ASSERT_TRUE(st == SensorState::ok || st == SensorState::stale || st == SensorState::settling)
          << "sensor " << k + 1 << " state " << static_cast<int>(st);
    }
  }
  EXPECT_EQ(run.pipeline.health().isolations_total, 0U);
  EXPECT_EQ(s5.missing_epochs, s5.late);  // every missing epoch of the slow node is a late one
  EXPECT_GT(s2.fresh_epochs, 2900U);
  EXPECT_GT(s3.fresh_epochs, 2900U);
}

}  // namespace
}  // namespace rimu::robustness
