// How the truth's expected health follows from what the nodes sent (docs/sim.md, "Expected
// health"), fed observation by observation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>

#include "drivers/node_sample.hpp"
#include "tools/sim/expected_health.hpp"

namespace rimu::sim {
namespace {

constexpr int kNodes = 7;
constexpr double kPeriod_s = 0.01;

// Feeds all nodes at 100 Hz for `duration_s`; `shape(node, t, o)` edits each node's observation.
void feed(ExpectedHealth& h, double duration_s, const std::function<void(int, double, SampleObservation&)>& shape) {
  std::int32_t raw = 0;
  for (int i = 0; i * kPeriod_s < duration_s; ++i) {
    const double t = i * kPeriod_s;
    for (int n = 0; n < kNodes; ++n) {
      SampleObservation o;
      o.time_s = t;
      o.transmitted = true;
      o.delivered = true;
      o.has_value = true;
      o.raw = ++raw;  // never two equal values in a row: no flat line
      o.receive_ns = static_cast<std::int64_t>((t + 0.001) * 1e9);
      shape(n, t, o);
      h.observe(n, o);
    }
  }
}

std::int64_t end_ns(double duration_s) { return static_cast<std::int64_t>(duration_s * 1e9); }

TEST(ExpectedHealth, HealthyNodesEndOk) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int, double, SampleObservation&) {});
  h.finish(end_ns(10.0));
  for (int n = 0; n < kNodes; ++n) {
    EXPECT_EQ(h.node(n).state, ExpectedState::ok);
    EXPECT_FALSE(h.node(n).marginal) << h.node(n).note;
  }
}

TEST(ExpectedHealth, DetectableDeviationLatchesFaultyAfterMinDetect) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n == 2 && t >= 4.0) o.deviation_sigmas = 6.0;
  });
  h.finish(end_ns(10.0));
  const NodeExpectation& e = h.node(2);
  EXPECT_EQ(e.state, ExpectedState::faulty);
  EXPECT_EQ(e.reason, ExpectedReason::parity);
  ASSERT_TRUE(e.detectable_by_s.has_value());
  EXPECT_NEAR(*e.detectable_by_s, 4.5, 0.011);  // the first sample 0.5 s into the run
  EXPECT_EQ(h.node(0).state, ExpectedState::ok);
}

TEST(ExpectedHealth, SmallDeviationIsOkAndMarginalOnlyAboveTheMarginalLevel) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n == 0 && t >= 2.0) o.deviation_sigmas = 0.5;  // below marginal
    if (n == 1 && t >= 2.0) o.deviation_sigmas = 3.0;  // between marginal and detectable
  });
  h.finish(end_ns(10.0));
  EXPECT_EQ(h.node(0).state, ExpectedState::ok);
  EXPECT_FALSE(h.node(0).marginal);
  EXPECT_EQ(h.node(1).state, ExpectedState::ok);
  EXPECT_TRUE(h.node(1).marginal);
  EXPECT_NE(h.node(1).note.find("3.00 sigma"), std::string::npos) << h.node(1).note;
}

TEST(ExpectedHealth, DeviationTooShortToDetectIsMarginal) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n == 4 && t >= 9.7) o.deviation_sigmas = 20.0;  // 0.3 s before the end
  });
  h.finish(end_ns(10.0));
  EXPECT_EQ(h.node(4).state, ExpectedState::ok);
  EXPECT_TRUE(h.node(4).marginal);
}

TEST(ExpectedHealth, FlaggedSamplesInterruptTheEvidence) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  // Deviating throughout, but flagged every 0.4 s: never 0.5 s of usable evidence.
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n != 3) return;
    o.deviation_sigmas = 10.0;
    if (static_cast<int>(std::lround(t * 100)) % 40 == 0) o.status = drivers::kNodeOverTemperature;
  });
  h.finish(end_ns(10.0));
  EXPECT_NE(h.node(3).state, ExpectedState::faulty);
  EXPECT_TRUE(h.node(3).marginal);
}

TEST(ExpectedHealth, BusDropsDoNotInterruptTheEvidence) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n != 3) return;
    if (t >= 2.0) o.deviation_sigmas = 10.0;
    if (static_cast<int>(std::lround(t * 100)) % 3 == 0) o.delivered = false;
  });
  h.finish(end_ns(10.0));
  EXPECT_EQ(h.node(3).state, ExpectedState::faulty);
}

TEST(ExpectedHealth, FlatLineLatchesAfterTwiceTheCheckLength) {
  TruthCriteria c;
  c.flat_line_epochs = 50;
  ExpectedHealth h(kNodes, c);
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n == 1 && t >= 2.995) o.raw = 42;               // stuck from 3 s: 100 equal values at 3.99 s
    if (n == 2 && t >= 2.995 && t < 3.695) o.raw = 43;  // 70 equal values: marginal only
  });
  h.finish(end_ns(10.0));
  EXPECT_EQ(h.node(1).state, ExpectedState::faulty);
  EXPECT_EQ(h.node(1).reason, ExpectedReason::flat_line);
  EXPECT_NEAR(*h.node(1).detectable_by_s, 3.99, 1e-9);
  EXPECT_EQ(h.node(2).state, ExpectedState::ok);
  EXPECT_TRUE(h.node(2).marginal);
  EXPECT_EQ(h.node(2).longest_flat_run, 70U);
}

TEST(ExpectedHealth, SilenceAtTheEndIsStaleButALatchedFaultStaysFaulty) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n == 6 && t >= 8.0) o.transmitted = o.delivered = false;
    if (n == 5 && t >= 2.0) o.deviation_sigmas = 10.0;
    if (n == 5 && t >= 6.0) o.transmitted = o.delivered = false;
    if (n == 4 && t >= 5.0 && t < 7.0) o.transmitted = o.delivered = false;  // back before the end
  });
  h.finish(end_ns(10.0));
  EXPECT_EQ(h.node(6).state, ExpectedState::stale);
  EXPECT_EQ(h.node(6).reason, ExpectedReason::no_data);
  EXPECT_FALSE(h.node(6).marginal);
  EXPECT_EQ(h.node(5).state, ExpectedState::faulty);
  EXPECT_EQ(h.node(4).state, ExpectedState::ok);
}

TEST(ExpectedHealth, LastSampleFlaggedIsInvalidAndAClearedFlagIsOk) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n == 0 && t >= 5.0) o.status = drivers::kNodeSelfTestFailed;
    if (n == 1 && t >= 5.0) o.has_value = false;
    if (n == 2 && t >= 5.0 && t < 6.0) o.status = drivers::kNodeSaturated;
    if (n == 3 && t >= 5.0) o.status = drivers::kNodeSaturated | drivers::kNodeOverTemperature;
    if (n == 4 && t >= 5.0) o.status = drivers::kNodeOverTemperature;
  });
  h.finish(end_ns(10.0));
  EXPECT_EQ(h.node(0).state, ExpectedState::invalid);
  EXPECT_EQ(h.node(0).reason, ExpectedReason::node_self_test_failed);
  EXPECT_EQ(h.node(1).state, ExpectedState::invalid);
  EXPECT_EQ(h.node(1).reason, ExpectedReason::no_measurement);
  EXPECT_EQ(h.node(2).state, ExpectedState::ok);
  EXPECT_EQ(h.node(3).reason, ExpectedReason::node_saturated);  // the engine's precedence
  EXPECT_EQ(h.node(4).reason, ExpectedReason::node_over_temperature);
}

TEST(ExpectedHealth, DoubleFaultIsIsolableWithSevenButNotWithFiveInUse) {
  ExpectedHealth seven(kNodes, TruthCriteria{});
  feed(seven, 10.0, [](int n, double t, SampleObservation& o) {
    if ((n == 0 || n == 3) && t >= 2.0) o.deviation_sigmas = 7.0;
  });
  seven.finish(end_ns(10.0));
  EXPECT_EQ(seven.node(0).state, ExpectedState::faulty);
  EXPECT_EQ(seven.node(3).state, ExpectedState::faulty);

  ExpectedHealth five(kNodes, TruthCriteria{});
  feed(five, 10.0, [](int n, double t, SampleObservation& o) {
    if (n >= 5) o.transmitted = o.delivered = false;  // two nodes gone from the start
    if ((n == 0 || n == 1) && t >= 2.0) o.deviation_sigmas = 7.0;
  });
  five.finish(end_ns(10.0));
  EXPECT_EQ(five.node(0).state, ExpectedState::ok);
  EXPECT_TRUE(five.node(0).marginal);
  EXPECT_NE(five.node(0).note.find("not isolable"), std::string::npos) << five.node(0).note;
  EXPECT_EQ(five.node(5).state, ExpectedState::stale);
}

TEST(ExpectedHealth, TripleFaultIsNotIsolable) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 10.0, [](int n, double t, SampleObservation& o) {
    if (n < 3 && t >= 2.0) o.deviation_sigmas = 9.0;
  });
  h.finish(end_ns(10.0));
  for (int n = 0; n < 3; ++n) {
    EXPECT_NE(h.node(n).state, ExpectedState::faulty);
    EXPECT_TRUE(h.node(n).marginal);
  }
}

TEST(ExpectedHealth, SequentialFaultsAreIsolatedOneAtATime) {
  ExpectedHealth h(kNodes, TruthCriteria{});
  feed(h, 12.0, [](int n, double t, SampleObservation& o) {
    if (n == 1 && t >= 2.0) o.deviation_sigmas = 8.0;
    if (n == 4 && t >= 5.0) o.deviation_sigmas = 8.0;
    if (n == 6 && t >= 8.0) o.deviation_sigmas = 8.0;  // the third, with five left in use
  });
  h.finish(end_ns(12.0));
  EXPECT_EQ(h.node(1).state, ExpectedState::faulty);
  EXPECT_EQ(h.node(4).state, ExpectedState::faulty);
  EXPECT_EQ(h.node(6).state, ExpectedState::faulty);
  EXPECT_LT(*h.node(1).detectable_by_s, *h.node(4).detectable_by_s);
  EXPECT_LT(*h.node(4).detectable_by_s, *h.node(6).detectable_by_s);
}

}  // namespace
}  // namespace rimu::sim
