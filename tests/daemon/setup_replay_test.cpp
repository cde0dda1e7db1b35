// Issue 18's three setup mistakes (and the other setup warnings) end to end: rimu-sim makes the
// log, the real rimud replays it, and the warning must be on stderr and in HEALTH's
// `warnings` with the setting to change; replayed again with that setting, it is gone.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rimud_process.hpp"

namespace {

using nlohmann::json;
using rimu::test::make_temp_dir;
using rimu::test::parse_json_lines;
using rimu::test::run_process;
using rimu::test::write_file;

struct Replay {
  std::string err;
  std::vector<json> lines;
  const json& final_health() const { return lines.back(); }
};

std::string scenario(const std::string& scenario_keys, double sigma = 0.01) {
  return "[scenario]\nduration_s = 10.0\nseed = 18\n" + scenario_keys + "\n[motion]\nkind = \"static\"\n" +
         "roll_deg = 10.0\npitch_deg = -5.0\n[sensors]\nsigma_mps2 = " + std::to_string(sigma) + "\n";
}

// The log rimu-sim writes for the scenario, in a fresh directory.
std::string simulate(const std::string& name, const std::string& scenario_text) {
  const std::string dir = make_temp_dir(name);
  write_file(dir + "/scenario.toml", scenario_text);
  const rimu::test::ProcessResult sim =
      run_process({RIMU_SIM_BINARY, dir + "/scenario.toml", "-o", dir + "/flight.log"});
  EXPECT_EQ(sim.exit_status, 0) << sim.err;
  return dir + "/flight.log";
}

Replay replay(const std::string& log, const std::string& config_text = "") {
  std::vector<std::string> argv{RIMUD_BINARY, "--replay", log, "--speed", "max"};
  if (!config_text.empty()) {
    const std::string config = log + ".toml";
    write_file(config, config_text);
    argv.insert(argv.end(), {"--config", config});
  }
  const rimu::test::ProcessResult r = run_process(argv);
  EXPECT_EQ(r.exit_status, 0) << r.err;
  Replay out{r.err, parse_json_lines(r.out)};
  EXPECT_FALSE(out.lines.empty()) << r.err;
  if (out.lines.empty()) out.lines.push_back(json::object({{"warnings", json::array()}}));
  return out;
}

// The final HEALTH's warning of that code; null when there is none.
json warning(const Replay& r, const std::string& code) {
  for (const json& w : r.final_health().at("warnings")) {
    if (w.at("code") == code) return w;
  }
  return nullptr;
}

TEST(SetupReplay, SixNodesOnOtherIdsWithNoConfigSuggestTheBaseId) {
  const std::string log = simulate("other_ids", scenario("node_count = 6\ncan_id_base = 0x200"));
  const Replay r = replay(log);
  const json w = warning(r, "unknown_node_ids");
  ASSERT_FALSE(w.is_null()) << r.final_health().dump(2);
  EXPECT_EQ(w.at("key"), "can.base_id");
  EXPECT_EQ(w.at("suggestion"), "0x200");
  EXPECT_NE(r.err.find("rimud: setup: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" frames on 0x201-0x206 look like 6 sensor nodes (node k at base + k): set [can] base_id = "
                       "0x200 and [imu] node_count = 6?"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(warning(r, "node_never_heard").is_null()) << "the 7 configured nodes were silent";

  const Replay fixed = replay(log, "[imu]\nnode_count = 6\n[can]\nbase_id = 0x200\n");
  EXPECT_EQ(fixed.final_health().at("warnings"), json::array()) << fixed.err;
  EXPECT_GT(fixed.final_health().at("epoch").get<int>(), 500);
}

TEST(SetupReplay, A200HzLogWith1000HzConfiguredSuggestsTheRate) {
  const std::string log = simulate("rate", scenario("rate_hz = 200.0"));
  const Replay r = replay(log, "[imu]\nsample_rate_hz = 1000\n");
  const json w = warning(r, "sample_rate_mismatch");
  ASSERT_FALSE(w.is_null()) << r.final_health().dump(2);
  EXPECT_EQ(w.at("key"), "imu.sample_rate_hz");
  EXPECT_EQ(w.at("suggestion"), "200");
  EXPECT_EQ(w.at("nodes"), json::array({1, 2, 3, 4, 5, 6, 7}));
  EXPECT_NE(r.err.find("rimud: setup: nodes 1-7 send at 200 Hz"), std::string::npos) << r.err;

  const Replay fixed = replay(log, "[imu]\nsample_rate_hz = 200\n");
  EXPECT_EQ(fixed.final_health().at("warnings"), json::array()) << fixed.err;
}

TEST(SetupReplay, NodeCountSixForgottenSuggestsIt) {
  const std::string log = simulate("six_nodes", scenario("node_count = 6"));
  const Replay r = replay(log);
  const json w = warning(r, "node_never_heard");
  ASSERT_FALSE(w.is_null()) << r.final_health().dump(2);
  EXPECT_EQ(w.at("key"), "imu.node_count");
  EXPECT_EQ(w.at("suggestion"), "6");
  EXPECT_EQ(w.at("nodes"), json::array({7}));
  EXPECT_NE(r.err.find("rimud: setup: node 7 (0x107) sent nothing in 5 s while nodes 1-6 did: if the IMU has 6 "
                       "nodes, set [imu] node_count = 6?"),
            std::string::npos)
      << r.err;
  // A warning is a health change: the HEALTH line that first carries it is pushed.
  bool pushed = false;
  for (std::size_t i = 0; i + 1 < r.lines.size(); ++i) pushed = pushed || !r.lines[i].at("warnings").empty();
  EXPECT_TRUE(pushed);

  const Replay fixed = replay(log, "[imu]\nnode_count = 6\n");
  EXPECT_EQ(fixed.final_health().at("warnings"), json::array()) << fixed.err;
}

TEST(SetupReplay, ASeventhNodeNotConfiguredSuggestsTheNodeCount) {
  const std::string log = simulate("seven_nodes", scenario(""));
  const Replay r = replay(log, "[imu]\nnode_count = 6\n");
  const json w = warning(r, "node_not_configured");
  ASSERT_FALSE(w.is_null()) << r.final_health().dump(2);
  EXPECT_EQ(w.at("key"), "imu.node_count");
  EXPECT_EQ(w.at("suggestion"), "7");
}

TEST(SetupReplay, ASigmaThreeTimesTooSmallIsMeasured) {
  const std::string log = simulate("sigma", scenario("", 0.03));
  const Replay r = replay(log);
  const json w = warning(r, "parity_too_large");
  ASSERT_FALSE(w.is_null()) << r.final_health().dump(2);
  EXPECT_EQ(w.at("key"), "noise.sigma_mps2");
  const double suggested = std::strtod(w.at("suggestion").get<std::string>().c_str(), nullptr);
  EXPECT_NEAR(suggested, 0.03, 0.003) << w.dump();

  const Replay fixed = replay(log, "[noise]\nsigma_mps2 = " + w.at("suggestion").get<std::string>() + "\n");
  EXPECT_EQ(fixed.final_health().at("warnings"), json::array()) << fixed.err;
}

TEST(SetupReplay, TheSampleLogHasNoWarnings) {
  const Replay r = replay(RIMUD_SAMPLE_LOG);
  for (const json& line : r.lines) EXPECT_EQ(line.at("warnings"), json::array()) << line.dump();
  EXPECT_EQ(r.err.find("rimud: setup:"), std::string::npos) << r.err;
}

TEST(SetupReplay, AUnitHintIsOnStderrAndInEveryHealthLine) {
  const std::string log = simulate("budget", scenario(""));
  const Replay r = replay(log, "[alignment]\nlatency_budget_us = 20\n");
  EXPECT_NE(r.err.find("rimud: setup: alignment.latency_budget_us = 20 is under one sample period"), std::string::npos)
      << r.err;
  for (const json& line : r.lines) {
    ASSERT_EQ(line.at("warnings").size(), 1U) << line.dump();
    EXPECT_EQ(line.at("warnings")[0].at("code"), "config_unit");
    EXPECT_TRUE(line.at("warnings")[0].at("since").is_null());
  }
}

}  // namespace
