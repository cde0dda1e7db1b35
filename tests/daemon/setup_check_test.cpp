// The setup check (daemon/pipeline/setup_check.hpp) on frames made here with the project's own
// encoder: each warning raised for the setup mistake it is about, with its key and suggestion,
// and not raised for a setup that matches the data. The unit hints and the radian cone refusal
// of the configuration loader too.
#include <gtest/gtest.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/config/unit_hints.hpp"
#include "daemon/pipeline/setup_check.hpp"
#include "drivers/transport/sample_codec.hpp"

namespace {

using rimu::daemon::DaemonConfig;
using rimu::daemon::SetupCheck;
using rimu::daemon::SetupCode;
using rimu::daemon::SetupWarning;

constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;

DaemonConfig config_of(const std::string& toml) { return rimu::daemon::load_config_text(toml, "t.toml"); }

// `count` nodes at base + k, each sending at rate_hz for seconds, interleaved in time order.
struct Bus {
  std::uint32_t base = 0x100;
  int count = 7;
  double rate_hz = 100.0;
};

void send(SetupCheck& check, const Bus& bus, double seconds, double from_s = 0.0) {
  const rimu::drivers::NodeIdMap map(bus.base, bus.count);
  const auto samples = static_cast<int>(seconds * bus.rate_hz);
  const auto first = static_cast<int>(from_s * bus.rate_hz);
  for (int i = first; i < first + samples; ++i) {
    for (int k = 1; k <= bus.count; ++k) {
      rimu::drivers::NodeSample s;
      s.node = k;
      s.has_value = true;
      s.specific_force_mps2 = 9.8 / std::sqrt(3.0);
      s.counter = static_cast<std::uint8_t>(i & 0x0F);
      s.node_time_us = static_cast<std::uint32_t>(1000 * k + std::lround(i * 1e6 / bus.rate_hz));
      rimu::drivers::ReceivedFrame f;
      f.frame = rimu::drivers::encode_sample(s, map);
      f.host_time_ns = kStart_ns + static_cast<std::int64_t>(std::llround(i * 1e9 / bus.rate_hz)) + k * 1000;
      check.observe_frame(f);
    }
  }
}

std::int64_t at(double seconds) { return kStart_ns + static_cast<std::int64_t>(seconds * 1e9); }

const SetupWarning* find(const SetupCheck& check, SetupCode code) {
  const auto& w = check.warnings();
  const auto it = std::find_if(w.begin(), w.end(), [&](const SetupWarning& x) { return x.code == code; });
  return it == w.end() ? nullptr : &*it;
}

std::string all_messages(const SetupCheck& check) {
  std::string out;
  for (const SetupWarning& w : check.warnings()) out += std::string(to_string(w.code)) + ": " + w.message + "\n";
  return out;
}

TEST(SetupCheck, AMatchingSetupRaisesNothing) {
  SetupCheck check(config_of(""));
  send(check, Bus{}, 10.0);
  EXPECT_EQ(check.evaluate(at(10.0)), 0U);
  EXPECT_TRUE(check.warnings().empty()) << all_messages(check);
  ASSERT_TRUE(check.measured_rate_hz(0x101).has_value());
  EXPECT_NEAR(*check.measured_rate_hz(0x101), 100.0, 0.1);
}

TEST(SetupCheck, NodesOnOtherIdsSuggestTheBaseIdAndCount) {
  SetupCheck check(config_of(""));
  send(check, Bus{0x200, 6, 100.0}, 10.0);
  EXPECT_GE(check.evaluate(at(10.0)), 1U);
  const SetupWarning* w = find(check, SetupCode::unknown_node_ids);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->key, "can.base_id");
  EXPECT_EQ(w->suggestion, "0x200");
  EXPECT_EQ(w->message,
            "6,000 frames on 0x201-0x206 look like 6 sensor nodes (node k at base + k): set [can] base_id = 0x200 and "
            "[imu] node_count = 6?");
  EXPECT_EQ(w->since_ns, at(10.0));
  // The configured nodes said nothing either, and that is said too.
  const SetupWarning* silent = find(check, SetupCode::node_never_heard);
  ASSERT_NE(silent, nullptr);
  EXPECT_EQ(silent->nodes.size(), 7U);
}

TEST(SetupCheck, TheBlocksRateIsSuggestedWhenItDiffers) {
  SetupCheck check(config_of(""));
  send(check, Bus{0x300, 7, 200.0}, 5.0);
  check.evaluate(at(5.0));
  const SetupWarning* w = find(check, SetupCode::unknown_node_ids);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->suggestion, "0x300");
  EXPECT_NE(w->message.find("[imu] sample_rate_hz = 200 (they send at 200 Hz)"), std::string::npos) << w->message;
}

TEST(SetupCheck, RandomFramesOnOtherIdsDoNotLookLikeNodes) {
  SetupCheck check(config_of(""));
  send(check, Bus{}, 10.0);
  std::uint32_t state = 12345;
  for (int i = 0; i < 3000; ++i) {
    rimu::drivers::ReceivedFrame f;
    f.frame.id = 0x300 + static_cast<std::uint32_t>(i % 4);
    f.frame.length = 8;
    for (int b = 0; b < 8; ++b) {
      state = state * 1103515245U + 12345U;
      f.frame.data[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(state >> 16U);
    }
    f.host_time_ns = at(i * 0.003);
    check.observe_frame(f);
  }
  check.evaluate(at(10.0));
  EXPECT_TRUE(check.warnings().empty()) << all_messages(check);
  EXPECT_FALSE(check.looks_like_node(0x300));
}

TEST(SetupCheck, ANodeRightAfterTheConfiguredOnesSuggestsTheNodeCount) {
  SetupCheck check(config_of("[imu]\nnode_count = 6\n"));
  send(check, Bus{0x100, 7, 100.0}, 5.0);
  check.evaluate(at(5.0));
  const SetupWarning* w = find(check, SetupCode::node_not_configured);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->key, "imu.node_count");
  EXPECT_EQ(w->suggestion, "7");
  EXPECT_EQ(w->nodes, std::vector<int>{7});
  EXPECT_NE(w->message.find("frames on 0x107 look like a sensor node's, right after the 6 configured nodes "
                            "(0x101-0x106): set [imu] node_count = 7?"),
            std::string::npos)
      << w->message;
}

TEST(SetupCheck, AMeasuredRateOtherThanTheConfiguredOneIsSaid) {
  SetupCheck check(config_of("[imu]\nsample_rate_hz = 1000\n"));
  send(check, Bus{0x100, 7, 200.0}, 5.0);
  check.evaluate(at(5.0));
  const SetupWarning* w = find(check, SetupCode::sample_rate_mismatch);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->key, "imu.sample_rate_hz");
  EXPECT_EQ(w->suggestion, "200");
  EXPECT_EQ(w->nodes.size(), 7U);
  EXPECT_NE(w->message.find("nodes 1-7 send at 200 Hz"), std::string::npos) << w->message;
  EXPECT_NE(w->message.find("[imu] sample_rate_hz is 1000: set [imu] sample_rate_hz = 200?"), std::string::npos)
      << w->message;
}

TEST(SetupCheck, ARateWithinItsToleranceIsNoMismatch) {
  SetupCheck check(config_of("[imu]\nsample_rate_hz = 1000\n"));
  send(check, Bus{0x100, 7, 980.0}, 3.0);  // 2 %: a crystal far off, not a setting
  check.evaluate(at(3.0));
  EXPECT_EQ(find(check, SetupCode::sample_rate_mismatch), nullptr) << all_messages(check);
}

TEST(SetupCheck, RatesAreNotJudgedBeforeEnoughFrames) {
  SetupCheck check(config_of("[imu]\nsample_rate_hz = 1000\n"));
  send(check, Bus{0x100, 7, 200.0}, 0.4);  // 80 steps per node
  check.evaluate(at(2.5));
  EXPECT_EQ(find(check, SetupCode::sample_rate_mismatch), nullptr) << all_messages(check);
}

TEST(SetupCheck, TheLastConfiguredNodeNeverHeardSuggestsTheNodeCount) {
  SetupCheck check(config_of(""));
  send(check, Bus{0x100, 6, 100.0}, 4.0);
  check.evaluate(at(4.0));
  EXPECT_EQ(find(check, SetupCode::node_never_heard), nullptr) << "judged before the grace time";
  send(check, Bus{0x100, 6, 100.0}, 2.0, 4.0);
  check.evaluate(at(6.0));
  const SetupWarning* w = find(check, SetupCode::node_never_heard);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->nodes, std::vector<int>{7});
  EXPECT_EQ(w->key, "imu.node_count");
  EXPECT_EQ(w->suggestion, "6");
  EXPECT_EQ(
      w->message,
      "node 7 (0x107) sent nothing in 5 s while nodes 1-6 did: if the IMU has 6 nodes, set [imu] node_count = 6?");
}

TEST(SetupCheck, ASilentNodeInTheMiddleHasNoCountToSuggest) {
  DaemonConfig c = config_of("[imu]\nnode_count = 6\n[[node]]\nid = 3\ncan_id = 0x300\n");
  SetupCheck check(c);
  send(check, Bus{0x100, 6, 100.0}, 6.0);  // 0x103 is nobody's now: not node 3
  check.evaluate(at(6.0));
  const SetupWarning* w = find(check, SetupCode::node_never_heard);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->nodes, std::vector<int>{3});
  EXPECT_TRUE(w->suggestion.empty());
  EXPECT_NE(w->message.find("node 3 (0x300) sent nothing in 5 s while the other nodes did"), std::string::npos)
      << w->message;
}

TEST(SetupCheck, ANodeHeardLateClearsItsWarning) {
  SetupCheck check(config_of(""));
  send(check, Bus{0x100, 6, 100.0}, 6.0);
  check.evaluate(at(6.0));
  ASSERT_NE(find(check, SetupCode::node_never_heard), nullptr);
  const std::uint64_t before = check.revision();
  send(check, Bus{0x100, 7, 100.0}, 2.0, 6.0);
  EXPECT_EQ(check.evaluate(at(8.0)), 0U);
  EXPECT_EQ(find(check, SetupCode::node_never_heard), nullptr) << all_messages(check);
  EXPECT_NE(check.revision(), before);
}

TEST(SetupCheck, AWarningKeepsWhenItWasRaisedAndIsNotRaisedTwice) {
  SetupCheck check(config_of(""));
  send(check, Bus{0x200, 6, 100.0}, 3.0);
  EXPECT_EQ(check.evaluate(at(3.0)), 1U);
  const std::uint64_t revision = check.revision();
  send(check, Bus{0x200, 6, 100.0}, 1.5, 3.0);
  EXPECT_EQ(check.evaluate(at(4.5)), 0U);  // before the grace time: the silent nodes are not judged yet
  EXPECT_EQ(check.revision(), revision) << "only the counts changed";
  const SetupWarning* w = find(check, SetupCode::unknown_node_ids);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->since_ns, at(3.0));
  EXPECT_EQ(w->message.rfind("2,700 frames", 0), 0U) << w->message;
}

// Epochs of fresh readings from the configuration's cone at rest, each node with white noise
// of true_sigma, interpolated as the aligner does: node k's samples a fraction k/n before the
// epoch (a fixed seed: the same draws every run).
void feed_readings(SetupCheck& check, const DaemonConfig& c, double true_sigma, int epochs, double rate_hz = 100.0) {
  const rimu::fdi::Geometry g = c.geometry();
  const Eigen::Vector3d f(0.0, 0.0, -9.80665);
  std::mt19937_64 rng(18);
  std::normal_distribution<double> noise(0.0, true_sigma);
  std::vector<rimu::fdi::SensorReading> r(static_cast<std::size_t>(c.node_count));
  for (int i = 0; i < epochs; ++i) {
    for (int k = 0; k < c.node_count; ++k) {
      // The aligner's cubic through three samples before the epoch and one after, at phase x.
      const double x = static_cast<double>(k) / c.node_count;
      const std::array<double, 4> weights = {(x + 1) * x * (x - 1) / -6.0, (x + 2) * x * (x - 1) / 2.0,
                                             -(x + 2) * (x + 1) * (x - 1) / 2.0, (x + 2) * (x + 1) * x / 6.0};
      double value = g.axis(k).dot(f);
      for (double w : weights) value += w * noise(rng);
      r[static_cast<std::size_t>(k)].value_mps2 = value;
    }
    check.observe_readings(r, at(2.0 + i / rate_hz));
  }
}

double suggested(const SetupWarning& w) { return std::strtod(w.suggestion.c_str(), nullptr); }

TEST(SetupCheck, ParityFarAboveChiSquareSuggestsTheMeasuredSigma) {
  const DaemonConfig c = config_of("");
  SetupCheck check(c);
  feed_readings(check, c, 0.03, 400);
  check.evaluate(at(6.0));
  const SetupWarning* w = find(check, SetupCode::parity_too_large);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_EQ(w->key, "noise.sigma_mps2");
  EXPECT_NEAR(suggested(*w), 0.03, 0.003) << w->message;
  EXPECT_NE(w->message.find(" times what the configured sigma gives (median of chi-square(4), cubic interpolation)"),
            std::string::npos)
      << w->message;
  EXPECT_EQ(check.parity_epochs(), 301U) << "the window closes after 3 s";
}

TEST(SetupCheck, ParityOfTheConfiguredNoiseRaisesNothing) {
  const DaemonConfig c = config_of("");
  SetupCheck check(c);
  feed_readings(check, c, 0.01, 400);
  check.evaluate(at(6.0));
  EXPECT_TRUE(check.warnings().empty()) << all_messages(check);
  EXPECT_NEAR(*check.parity_median_ratio(), SetupCheck::kCubicVarianceFactor, 0.15)
      << "the cubic's weights keep the noise's variance on average";
  EXPECT_NEAR(*check.sigma_ratio_squared(), 1.0, 0.15);
}

TEST(SetupCheck, ParityFarBelowChiSquareSaysTheSigmaHidesFaults) {
  const DaemonConfig c = config_of("[noise]\nsigma_mps2 = 0.1\n");
  SetupCheck check(c);
  feed_readings(check, c, 0.01, 400);
  check.evaluate(at(6.0));
  const SetupWarning* w = find(check, SetupCode::parity_too_small);
  ASSERT_NE(w, nullptr) << all_messages(check);
  EXPECT_NEAR(suggested(*w), 0.01, 0.001) << w->message;
}

TEST(SetupCheck, PerNodeSigmasAreWhitened) {
  // Node 2 is noisier and configured so: nothing to say.
  const DaemonConfig c = config_of("[[node]]\nid = 2\nsigma_mps2 = 0.05\n");
  SetupCheck check(c);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<rimu::fdi::SensorReading> r(7);
  for (int i = 0; i < 400; ++i) {
    for (int k = 0; k < 7; ++k) r[static_cast<std::size_t>(k)].value_mps2 = (k == 1 ? 0.05 : 0.01) * unit(rng);
    check.observe_readings(r, at(2.0 + i / 100.0));
  }
  check.evaluate(at(6.0));
  EXPECT_TRUE(check.warnings().empty()) << all_messages(check);
}

TEST(SetupCheck, ParityIsJudgedOnlyOnceItsWindowIsFull) {
  const DaemonConfig c = config_of("");
  SetupCheck check(c);
  feed_readings(check, c, 0.03, 250);  // 2.5 s at 100 Hz
  check.evaluate(at(4.5));
  EXPECT_EQ(find(check, SetupCode::parity_too_large), nullptr);
  EXPECT_EQ(check.parity_epochs(), 250U);
}

TEST(SetupCheck, EpochsWithANodeNotFreshDoNotCount) {
  const DaemonConfig c = config_of("");
  SetupCheck check(c);
  std::vector<rimu::fdi::SensorReading> r(7);
  r[6].status = rimu::fdi::ReadingStatus::stale;
  for (int i = 0; i < 400; ++i) check.observe_readings(r, at(2.0 + i / 100.0));
  EXPECT_EQ(check.parity_epochs(), 0U);
}

TEST(SetupCheck, ParityIsNotBlamedOnSigmaWhileTheNodesAreWrong) {
  // Seven nodes on the bus, six configured: the six-node cone is the wrong geometry for them.
  const DaemonConfig c = config_of("[imu]\nnode_count = 6\n");
  SetupCheck check(c);
  feed_readings(check, c, 0.03, 400);
  send(check, Bus{0x100, 7, 100.0}, 6.0);
  check.evaluate(at(6.0));
  EXPECT_NE(find(check, SetupCode::node_not_configured), nullptr) << all_messages(check);
  EXPECT_EQ(find(check, SetupCode::parity_too_large), nullptr) << all_messages(check);
}

TEST(SetupCheck, TheConfigurationsUnitHintsAreWarningsFromTheStart) {
  SetupCheck check(config_of("[imu]\nsample_rate_hz = 1000\n[alignment]\nlatency_budget_us = 20\n"));
  ASSERT_EQ(check.warnings().size(), 1U);
  const SetupWarning& w = check.warnings().front();
  EXPECT_EQ(w.code, SetupCode::config_unit);
  EXPECT_EQ(w.key, "alignment.latency_budget_us");
  EXPECT_EQ(w.suggestion, "20000");
  EXPECT_EQ(w.since_ns, 0);
  send(check, Bus{0x100, 7, 1000.0}, 3.0);
  check.evaluate(at(3.0));
  EXPECT_EQ(check.warnings().size(), 1U) << all_messages(check);
}

std::vector<rimu::daemon::UnitHint> hints_of(const std::string& toml) {
  return rimu::daemon::unit_hints(config_of(toml));
}

TEST(UnitHints, ALatencyBudgetUnderOneSamplePeriodIsMilliseconds) {
  const auto h = hints_of("[imu]\nsample_rate_hz = 1000\n[alignment]\nlatency_budget_us = 20\n");
  ASSERT_EQ(h.size(), 1U);
  EXPECT_EQ(h[0].message,
            "alignment.latency_budget_us = 20 is under one sample period (1000 us at 1000 Hz): most epochs will go out "
            "before their nodes' next sample and count them missing; the key is in microseconds: if 20 was meant in "
            "ms, set 20000");
  EXPECT_TRUE(hints_of("[imu]\nsample_rate_hz = 1000\n[alignment]\nlatency_budget_us = 1000\n").empty());
}

TEST(UnitHints, ASigmaOfATenthOfAGOrMoreIsMilliG) {
  const auto h = hints_of("[noise]\nsigma_mps2 = 10\n");
  ASSERT_EQ(h.size(), 1U);
  EXPECT_EQ(h[0].key, "noise.sigma_mps2");
  EXPECT_EQ(h[0].suggestion, "0.09807");
  EXPECT_NE(h[0].message.find("if it was meant in mg, set 0.09807"), std::string::npos) << h[0].message;
}

TEST(UnitHints, ANodesOwnSigmaIsCheckedToo) {
  const auto h = hints_of("[[node]]\nid = 4\nsigma_mps2 = 0.00001\n");
  ASSERT_EQ(h.size(), 1U);
  EXPECT_EQ(h[0].key, "node.sigma_mps2");
  EXPECT_NE(h[0].message.find("node 4's sigma_mps2 = 1e-05 m/s^2 is below"), std::string::npos) << h[0].message;
}

TEST(UnitHints, ARateUnderTenHertzIsKilohertz) {
  const auto h = hints_of("[imu]\nsample_rate_hz = 1\n[alignment]\nlatency_budget_us = 1000000\n");
  ASSERT_EQ(h.size(), 1U);
  EXPECT_EQ(h[0].key, "imu.sample_rate_hz");
  EXPECT_EQ(h[0].suggestion, "1000");
}

TEST(UnitHints, TheDefaultsHaveNone) { EXPECT_TRUE(hints_of("").empty()); }

TEST(ConeAngleCheck, AnAngleInRadiansIsRefusedWithItsDegrees) {
  try {
    (void)config_of("[geometry]\ncone_half_angle_deg = 0.9553\n");
    FAIL() << "0.9553 degrees was accepted";
  } catch (const rimu::daemon::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("t.toml:2: geometry.cone_half_angle_deg: 0.9553 degrees is too narrow a cone for FDI (under "
                        "2); the key is in degrees: if 0.9553 is radians, set 54.73"),
              std::string::npos)
        << what;
  }
  EXPECT_NO_THROW((void)config_of("[geometry]\ncone_half_angle_deg = 2\n"));
}

}  // namespace
