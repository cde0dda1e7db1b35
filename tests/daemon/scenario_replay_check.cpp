// The daemon's regression by replay (gpsd style): one rimu-sim scenario's candump log through
// `rimud --replay --speed max`, its HEALTH timeline compared with the scenario's truth file.
//
//   scenario_replay_check RIMUD LOG TRUTH WORKDIR
//
// Checks: exit 0; every line a well-formed HEALTH object, epochs increasing, the last line
// the final state; each node's final state the truth's (marginal nodes excepted); every
// isolation after its fault's onset and no later than the isolation target below; no node
// without a detectable fault is ever isolated; a bus-off in the truth is seen in HEALTH.
// The replay's output is left in WORKDIR/<scenario>.health.jsonl for tests/schema.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "replay/iso_time.hpp"
#include "final_state_check.hpp"
#include "health_shape.hpp"
#include "rimud_process.hpp"

namespace {

using nlohmann::json;

std::string g_rimud, g_log, g_truth, g_workdir;

// The isolation target: a fault the truth calls detectable by time D (it has shown >= 5
// sigma for 0.5 s, or a flat line for twice flat_line_epochs) must be latched by D + 1 s.
// The sequential detector's longest window is 64 epochs (0.64 s at 100 Hz), so one second
// past the truth's own bound is a margin, not a loophole.
constexpr double kIsolationAllowance_s = 1.0;

// bugprone-exception-escape blames the implicit noexcept special members, which only move and
// destroy nlohmann::json and strings; none of our code throws there.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct Replay {
  json truth;
  std::vector<json> lines;
  rimu::test::ProcessResult process;
  std::int64_t start_ns = 0;
  int node_count = 0;
};

const Replay& replay() {
  static const Replay r = [] {
    Replay out;
    out.truth = json::parse(rimu::test::read_file(g_truth));
    const json& sc = out.truth["scenario"];
    out.start_ns = sc["start_time_ns"].get<std::int64_t>();
    out.node_count = sc["node_count"].get<int>();
    // The configuration the scenario's nodes were built for.
    const std::string config = g_workdir + "/" + sc["name"].get<std::string>() + ".toml";
    rimu::test::write_file(config, "[imu]\nnode_count = " + std::to_string(out.node_count) +
                                       "\nsample_rate_hz = " + std::to_string(sc["rate_hz"].get<double>()) +
                                       "\n[can]\nbase_id = " + std::to_string(sc["can_id_base"].get<int>()) +
                                       "\n[[source]]\nname = \"" + sc["interface"].get<std::string>() +
                                       "\"\ninterface = \"" + sc["interface"].get<std::string>() + "\"\n");
    out.process = rimu::test::run_process({g_rimud, "--replay", g_log, "--speed", "max", "--config", config});
    out.lines = rimu::test::parse_json_lines(out.process.out);
    // Kept for schema.scenario_outputs (tests/schema), which validates every line against
    // schema/ without replaying the scenario a second time.
    rimu::test::write_file(g_workdir + "/" + sc["name"].get<std::string>() + ".health.jsonl", out.process.out);
    return out;
  }();
  return r;
}

double seconds_of(const Replay& r, const json& health) {
  const std::optional<std::int64_t> t = rimu::replay::parse_iso_time(health["time"].get<std::string>());
  return t ? static_cast<double>(*t - r.start_ns) * 1e-9 : std::nan("");
}

TEST(ScenarioReplay, ExitsZeroWithHealthLines) {
  const Replay& r = replay();
  EXPECT_EQ(r.process.exit_status, 0) << r.process.err;
  ASSERT_GE(r.lines.size(), 2U) << r.process.err;
  std::uint64_t previous = 0;
  for (std::size_t i = 0; i < r.lines.size(); ++i) {
    rimu::test::expect_health_shape(r.lines[i], r.node_count, "line " + std::to_string(i + 1));
    const auto epoch = r.lines[i]["epoch"].get<std::uint64_t>();
    if (i + 1 < r.lines.size()) {
      EXPECT_GT(epoch, previous) << "line " << i + 1;
    } else {
      EXPECT_GE(epoch, previous) << "the final line repeats or follows the last change";
    }
    previous = epoch;
  }
  // The summary on stderr counts the same epochs the final line reports.
  EXPECT_NE(r.process.err.find(std::to_string(previous) + " epochs"), std::string::npos) << r.process.err;
  EXPECT_NE(r.process.err.find(" 0 malformed lines"), std::string::npos) << r.process.err;
}

TEST(ScenarioReplay, FinalStateMatchesTruth) {
  const Replay& r = replay();
  ASSERT_FALSE(r.lines.empty());
  for (const std::string& mismatch : rimu::test::final_state_mismatches(r.truth, r.lines.back())) {
    ADD_FAILURE() << mismatch;
  }
}

// Each scenario is replayed with the configuration its truth implies: the setup check
// (docs/daemon.md, "Setup check") must find nothing wrong with it, faults, dropouts, junk
// traffic and motion included.
TEST(ScenarioReplay, ARightSetupHasNoSetupWarnings) {
  const Replay& r = replay();
  ASSERT_FALSE(r.lines.empty());
  EXPECT_EQ(r.lines.back().at("warnings"), nlohmann::json::array()) << r.process.err;
}

TEST(ScenarioReplay, IsolationTimesWithinTargets) {
  const Replay& r = replay();
  for (const json& node : r.truth["nodes"]) {
    const int k = node["node"].get<int>();
    const json& expected = node["expected"];
    if (expected["marginal"].get<bool>()) continue;
    std::optional<double> isolated_s;
    for (const json& h : r.lines) {
      if (h["sensors"][static_cast<std::size_t>(k - 1)]["state"] == "faulty") {
        isolated_s = seconds_of(r, h);
        break;
      }
    }
    if (expected["state"] != "faulty") {
      EXPECT_FALSE(isolated_s.has_value()) << "node " << k << " (truth: " << expected["state"] << ") was isolated at "
                                           << isolated_s.value_or(0.0) << " s";
      continue;
    }
    ASSERT_TRUE(isolated_s.has_value()) << "node " << k << " never isolated";
    double onset_s = 1e300;
    for (const json& f : node["faults"]) onset_s = std::min(onset_s, f["onset_s"].get<double>());
    const double detectable_by_s = expected["detectable_by_s"].is_number() ? expected["detectable_by_s"].get<double>()
                                                                           : onset_s;
    const double target_s = std::max(detectable_by_s, onset_s + 0.5) + kIsolationAllowance_s;
    EXPECT_GE(*isolated_s, onset_s) << "node " << k << " isolated before its fault began";
    EXPECT_LE(*isolated_s, target_s) << "node " << k << " isolated at " << *isolated_s << " s, onset " << onset_s
                                     << " s, detectable by " << detectable_by_s << " s";
    RecordProperty("node_" + std::to_string(k) + "_isolation_delay_ms",
                   static_cast<int>(std::lround((*isolated_s - onset_s) * 1000.0)));
  }
}

// Issue 18: a latched sensor's fault magnitude is this epoch's estimate, and its own
// uncertainty is reported beside it: for a constant bias (one fault of kind bias that never
// ends) the last HEALTH's fault_estimate lies within 2 fault_sigma of the injected magnitude,
// at rest and under motion (scenarios differ in motion; each has its own seed).
TEST(ScenarioReplay, AConstantBiasIsEstimatedWithinTwoOfItsSigmas) {
  const Replay& r = replay();
  ASSERT_FALSE(r.lines.empty());
  const json& last = r.lines.back();
  for (const json& node : r.truth["nodes"]) {
    const json& faults = node["faults"];
    if (faults.size() != 1 || faults[0]["kind"] != "bias" || !faults[0]["end_s"].is_null()) continue;
    const int k = node["node"].get<int>();
    const json& sensor = last["sensors"][static_cast<std::size_t>(k - 1)];
    if (sensor["state"] != "faulty") continue;  // IsolationTimesWithinTargets judges that
    const double truth = faults[0]["magnitude"].get<double>();
    const double estimate = sensor["fault_estimate"].get<double>();
    const double sigma = sensor["fault_sigma"].get<double>();
    EXPECT_GT(sigma, 0.0) << "node " << k << ": no uncertainty beside the estimate";
    EXPECT_LE(std::abs(estimate - truth), 2.0 * sigma)
        << "node " << k << ": fault_estimate " << estimate << " +- " << sigma << ", injected " << truth << " ("
        << r.truth["scenario"]["motion"] << " motion)";
    RecordProperty("node_" + std::to_string(k) + "_fault_estimate_z",
                   std::to_string(sigma > 0.0 ? (estimate - truth) / sigma : 0.0));
  }
}

TEST(ScenarioReplay, BusEventsReachHealth) {
  const Replay& r = replay();
  bool truth_bus_off = false;
  for (const json& e : r.truth["bus_events"]) truth_bus_off = truth_bus_off || e["kind"] == "bus_off";
  bool seen_bus_off = false;
  for (const json& h : r.lines) seen_bus_off = seen_bus_off || h["bus"]["state"] == "bus_off";
  EXPECT_EQ(seen_bus_off, truth_bus_off);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s RIMUD LOG TRUTH WORKDIR\n", argv[0]);
    return 2;
  }
  g_rimud = argv[1];
  g_log = argv[2];
  g_truth = argv[3];
  g_workdir = argv[4];
  return RUN_ALL_TESTS();
}
