// The meanings docs/protocol.md gives HEALTH's fields ("What the HEALTH fields mean"), held to
// what `rimud --replay` prints for the committed sample (manoeuvres, a 0.08 m/s^2 bias step on
// node 3 at 4 s): the first seconds read as settling, not as failures; the latched fault is a
// confident `faulty` of the sequential detector's single hypothesis; `since` is its isolation.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "replay/iso_time.hpp"
#include "rimud_process.hpp"

namespace {

using nlohmann::json;

// daemon/samples/sample.truth.json: start_time_ns and the fault's onset.
constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000;
constexpr std::int64_t kOnsetNs = kStartNs + 4'000'000'000;

const std::vector<json>& sample_lines() {
  static const std::vector<json> lines = [] {
    const auto r = rimu::test::run_process({RIMUD_BINARY, "--replay", RIMUD_SAMPLE_LOG, "--speed", "max"});
    EXPECT_EQ(r.exit_status, 0) << r.err;
    return rimu::test::parse_json_lines(r.out);
  }();
  return lines;
}

TEST(HealthReplaySemantics, TheFirstSecondsAreSettlingNotOkAndNotStale) {
  const std::vector<json>& lines = sample_lines();
  ASSERT_GE(lines.size(), 3U);
  const json& first = lines.front();
  EXPECT_EQ(first["fault"]["capability"], "settling");
  for (const json& s : first["sensors"]) {
    EXPECT_EQ(s["state"], "settling") << s.dump();
    EXPECT_EQ(s["confidence"], 0.0) << s.dump();
    EXPECT_FALSE(s["in_use"].get<bool>()) << s.dump();
  }
  // Frames arrive all through the sample: never stale, and every sensor is judged in the end.
  bool all_judged = false;
  for (const json& h : lines) {
    int ok = 0;
    for (const json& s : h["sensors"]) {
      EXPECT_NE(s["state"], "stale") << "epoch " << h["epoch"] << ": " << s.dump();
      if (s["state"] == "settling") EXPECT_EQ(s["confidence"], 0.0) << s.dump();
      if (s["state"] == "ok") {
        ++ok;
        EXPECT_TRUE(s["in_use"].get<bool>()) << s.dump();
      }
    }
    all_judged = all_judged || ok == 7;
  }
  EXPECT_TRUE(all_judged) << "the clocks settle within the sample's first seconds";
}

TEST(HealthReplaySemantics, TheLatchedFaultIsAConfidentFaultyIsolatedAfterItsOnset) {
  const json& last = sample_lines().back();
  EXPECT_EQ(last["detector"], "sequential");
  EXPECT_EQ(last["method"], "epsa");
  EXPECT_EQ(last["fault"]["last_class"], "sequential_single");
  const json& node3 = last["sensors"][2];
  ASSERT_EQ(node3["state"], "faulty");
  EXPECT_EQ(node3["reason"], "parity_single");
  EXPECT_GT(node3["confidence"].get<double>(), 0.99);
  // `since` is the isolation time: after the onset, and the epoch in which it was latched.
  std::string isolated_at;
  for (const json& h : sample_lines()) {
    for (const json& id : h["fault"]["isolated_now"])
      if (id == 3) isolated_at = h["time"].get<std::string>();
  }
  EXPECT_EQ(node3["since"], isolated_at);
  EXPECT_GT(node3["since"].get<std::string>(), rimu::replay::iso_time_string(kOnsetNs));
  for (int k : {0, 1, 3, 4, 5, 6}) {
    EXPECT_EQ(last["sensors"][static_cast<std::size_t>(k)]["state"], "ok");
    EXPECT_GT(last["sensors"][static_cast<std::size_t>(k)]["confidence"].get<double>(), 0.5);
  }
}

// The sample manoeuvres, so a suspect may also be weak evidence being confirmed over motion
// (`dynamics`, docs/fdi.md section 7); never a suspect without a reason.
TEST(HealthReplaySemantics, ASuspectNamesItsHypothesis) {
  for (const json& h : sample_lines()) {
    for (const json& s : h["sensors"]) {
      if (s["state"] == "suspect")
        EXPECT_TRUE(s["reason"] == "parity_single" || s["reason"] == "parity_double" || s["reason"] == "dynamics") << s;
      if (s["state"] == "ok") EXPECT_EQ(s["reason"], "none") << s;
    }
  }
}

}  // namespace
