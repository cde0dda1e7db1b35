// Reading scenario files: defaults, every section, and a clear error (file, line, key) for
// each kind of mistake.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <initializer_list>
#include <string>

#include "fdi/geometry.hpp"
#include "tools/sim/scenario_error.hpp"
#include "tools/sim/scenario_file.hpp"
#include "sim_test_support.hpp"

namespace rimu::sim {
namespace {

using testing::scenario_from;
using testing::temp_path;
using testing::write_file;

// Parses `toml` and expects a ScenarioError at `line` whose message holds every fragment.
void expect_error(const std::string& toml, int line, std::initializer_list<std::string> fragments,
                  const ScenarioOverrides& overrides = {}) {
  try {
    parse_scenario(toml, "dir/test.toml", overrides);
    ADD_FAILURE() << "no error for:\n" << toml;
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "dir/test.toml");
    EXPECT_EQ(e.line(), line) << e.what();
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("dir/test.toml:" + std::to_string(line) + ": ", 0), 0U) << what;
    for (const std::string& f : fragments)
      EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
  }
}

TEST(ScenarioFile, DefaultsAreTheProtocolDefaults) {
  const Scenario s = scenario_from("[scenario]\nduration_s = 10\n", "some/where/quiet.toml");
  EXPECT_EQ(s.name, "quiet");
  EXPECT_EQ(s.duration_s, 10.0);
  EXPECT_EQ(s.rate_hz, 100.0);
  EXPECT_EQ(s.can_id_base, 0x100U);
  EXPECT_EQ(s.node_count, 7);
  EXPECT_EQ(s.interface, "can0");
  EXPECT_EQ(s.drift_limit_ppm, 100.0);
  EXPECT_EQ(s.bus.latency.min_ms, 0.1);
  EXPECT_EQ(s.bus.latency.max_ms, 5.0);
  EXPECT_EQ(s.bus.drop_rate, 0.0);
  EXPECT_FALSE(s.seed.has_value());
  EXPECT_EQ(s.motion.kind, MotionKind::static_attitude);
  ASSERT_EQ(s.sensors.size(), 7U);
  EXPECT_EQ(s.sensors[0].sigma_mps2, 0.01);
  EXPECT_NEAR(s.sensors[0].range_mps2, 16 * 9.80665, 1e-9);
  const fdi::Geometry cone = fdi::Geometry::cone();
  ASSERT_EQ(s.axes.size(), 7U);
  for (int k = 0; k < 7; ++k) {
    for (int c = 0; c < 3; ++c)
      EXPECT_DOUBLE_EQ(s.axes[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)], cone.axes()(k, c));
  }
  EXPECT_TRUE(s.faults.empty());
  EXPECT_TRUE(s.declared_states.empty());
}

TEST(ScenarioFile, ReadsEverySection) {
  const Scenario s = scenario_from(R"(
[scenario]
name = "full"
description = "all keys"
seed = 42
duration_s = 30
rate_hz = 250
start_time_s = 1600000000.5
interface = "vcan3"
can_id_base = 0x200
node_count = 6
cone_half_angle_deg = 50

[clocks]
drift_limit_ppm = 20
[[clocks.node]]
node = 2
offset_us = 100
drift_ppm = -12.5
phase_us = 1000
counter_start = 9
reboot_at_s = 10
reboot_gap_s = 0.5
reboot_counter = "restarts"
reboot_clock_us = 7

[sensors]
sigma_mps2 = 0.02
bias_walk_mps2_per_sqrt_s = 0.001
[[sensors.node]]
node = 6
sigma_mps2 = 0.05
bias_mps2 = -0.01
range_mps2 = 20

[bus]
latency_min_ms = 1
latency_max_ms = 2
tail_probability = 0.1
tail_max_ms = 30
drop_rate = 0.05
[[bus.event]]
at_s = 3
kind = "bus_off"
off_for_s = 1.5
[bus.background]
standard_hz = 1
extended_hz = 2
remote_hz = 3
fd_hz = 4
wrong_length_hz = 5

[motion]
kind = "sinusoids"
roll_deg = 1
pitch_deg = 2
yaw_deg = 3
gravity_mps2 = 9.81
[[motion.sinusoid]]
axis = "y"
amplitude_mps2 = 1.5
frequency_hz = 2
phase_deg = 45

[[fault]]
node = 1
kind = "intermittent"
onset_s = 5
end_s = 25
magnitude_mps2 = -0.2
on_s = 0.5
off_s = 1.5

[[fault]]
node = 6
kind = "noise"
onset_s = 1
noise_factor = 4

[truth]
detectable_sigmas = 6
marginal_sigmas = 2
min_detect_s = 1
flat_line_epochs = 20
stale_after_s = 0.25

[expected]
states = ["faulty", "ok", "ok", "ok", "ok", "faulty"]
)");
  EXPECT_EQ(s.name, "full");
  EXPECT_EQ(*s.seed, 42U);
  EXPECT_EQ(s.rate_hz, 250.0);
  EXPECT_EQ(s.start_time_s, 1600000000.5);
  EXPECT_EQ(s.interface, "vcan3");
  EXPECT_EQ(s.can_id_base, 0x200U);
  EXPECT_EQ(s.node_count, 6);
  EXPECT_NEAR(s.axes[0][2], std::cos(50.0 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_EQ(s.drift_limit_ppm, 20.0);
  const NodeClockSpec& c = s.clocks[1];
  EXPECT_EQ(*c.offset_us, 100.0);
  EXPECT_EQ(*c.drift_ppm, -12.5);
  EXPECT_EQ(*c.phase_us, 1000.0);
  EXPECT_EQ(*c.counter_start, 9);
  EXPECT_EQ(*c.reboot_at_s, 10.0);
  EXPECT_EQ(c.reboot_gap_s, 0.5);
  EXPECT_EQ(c.reboot_counter, CounterAfterReboot::restarts);
  EXPECT_EQ(*c.reboot_clock_us, 7.0);
  EXPECT_FALSE(s.clocks[0].drift_ppm.has_value());
  EXPECT_EQ(s.sensors[0].sigma_mps2, 0.02);
  EXPECT_EQ(s.sensors[0].bias_walk_mps2_per_sqrt_s, 0.001);
  EXPECT_EQ(s.sensors[5].sigma_mps2, 0.05);
  EXPECT_EQ(s.sensors[5].bias_mps2, -0.01);
  EXPECT_EQ(s.sensors[5].range_mps2, 20.0);
  EXPECT_EQ(s.sensors[5].bias_walk_mps2_per_sqrt_s, 0.001);  // the [sensors] value, not overridden
  EXPECT_EQ(s.bus.latency.min_ms, 1.0);
  EXPECT_EQ(s.bus.latency.tail_max_ms, 30.0);
  EXPECT_EQ(s.bus.drop_rate, 0.05);
  ASSERT_EQ(s.bus.events.size(), 1U);
  EXPECT_EQ(s.bus.events[0].kind, BusEventKind::bus_off);
  EXPECT_EQ(*s.bus.events[0].off_for_s, 1.5);
  EXPECT_EQ(s.bus.background.fd_hz, 4.0);
  EXPECT_EQ(s.bus.background.total_hz(), 15.0);
  EXPECT_EQ(s.motion.kind, MotionKind::sinusoids);
  ASSERT_EQ(s.motion.sinusoids.size(), 1U);
  EXPECT_EQ(s.motion.sinusoids[0].axis, 1);
  EXPECT_EQ(s.motion.sinusoids[0].phase_deg, 45.0);
  ASSERT_EQ(s.faults.size(), 2U);
  EXPECT_EQ(s.faults[0].kind, FaultKind::intermittent);
  EXPECT_EQ(*s.faults[0].end_s, 25.0);
  EXPECT_EQ(s.faults[0].magnitude_mps2, -0.2);
  EXPECT_EQ(s.faults[1].noise_factor, 4.0);
  EXPECT_GT(s.faults[1].source_line, 0);
  EXPECT_EQ(s.truth.detectable_sigmas, 6.0);
  EXPECT_EQ(s.truth.flat_line_epochs, 20);
  EXPECT_EQ(s.truth.stale_after_s, 0.25);
  ASSERT_EQ(s.declared_states.size(), 6U);
  EXPECT_EQ(s.declared_states[5], "faulty");
}

TEST(ScenarioFile, UnknownKeyNamesTheFileLineAndKey) {
  expect_error("[scenario]\nduration_s = 10\nrate = 100\n", 3, {"[scenario]", "key 'rate'", "unknown key", "rate_hz"});
}

TEST(ScenarioFile, UnknownKeyInAFaultNamesWhichFault) {
  expect_error(R"([scenario]
duration_s = 10
[[fault]]
node = 1
kind = "bias"
onset_s = 1
magnitude_mps2 = 0.1
[[fault]]
node = 2
kind = "bias"
onset_s = 1
magnitude = 0.1
)",
               12, {"[[fault]] #2", "key 'magnitude'", "unknown key"});
}

TEST(ScenarioFile, KeysOfAnotherFaultKindAreUnknown) {
  expect_error("[scenario]\nduration_s = 10\n[[fault]]\nnode = 1\nkind = \"ramp\"\nonset_s = 1\nmagnitude_mps2 = 0.1\n",
               7, {"key 'magnitude_mps2'", "unknown key", "rate_mps2_per_s"});
}

TEST(ScenarioFile, UnknownTableIsRefused) {
  expect_error("[scenario]\nduration_s = 10\n[sensor]\nsigma_mps2 = 0.1\n", 3,
               {"key 'sensor'", "unknown key", "sensors"});
}

TEST(ScenarioFile, NegativeRateIsOutOfRange) {
  expect_error("[scenario]\nduration_s = 10\nrate_hz = -5\n", 3, {"key 'rate_hz'", "-5 is outside [10, 1000]"});
}

TEST(ScenarioFile, RateAboveOneKilohertzIsOutOfRange) {
  expect_error("[scenario]\nduration_s = 10\nrate_hz = 2000\n", 3, {"key 'rate_hz'", "2000 is outside [10, 1000]"});
}

TEST(ScenarioFile, NodeNineOfSevenDoesNotExist) {
  expect_error("[scenario]\nduration_s = 10\n\n[[fault]]\nnode = 9\nkind = \"stuck\"\nonset_s = 1\n", 5,
               {"[[fault]] #1", "key 'node'", "node 9 does not exist", "1..7"});
}

TEST(ScenarioFile, NodeOfAPerNodeTableMustExist) {
  expect_error("[scenario]\nduration_s = 10\nnode_count = 5\n[[sensors.node]]\nnode = 6\nsigma_mps2 = 0.1\n", 5,
               {"[[sensors.node]] #1", "node 6 does not exist", "1..5"});
}

TEST(ScenarioFile, OnsetAfterTheEndIsRefused) {
  expect_error(
      "[scenario]\nduration_s = 20\n[[fault]]\nnode = 2\nkind = \"bias\"\nonset_s = 25\nmagnitude_mps2 = 0.1\n", 6,
      {"key 'onset_s'", "onset 25 s is not before the end of the scenario (20 s)"});
}

TEST(ScenarioFile, OnsetIsCheckedAgainstTheOverriddenDuration) {
  ScenarioOverrides o;
  o.duration_s = 4.0;
  expect_error("[scenario]\nduration_s = 20\n[[fault]]\nnode = 2\nkind = \"stuck\"\nonset_s = 5\n", 6,
               {"key 'onset_s'", "(4 s, from --duration-s)"}, o);
  o.duration_s = 60.0;
  o.rate_hz = 1000.0;
  const Scenario s =
      parse_scenario("[scenario]\nduration_s = 20\n[[fault]]\nnode = 2\nkind = \"stuck\"\nonset_s = 50\n", "t.toml", o);
  EXPECT_EQ(s.duration_s, 60.0);
  EXPECT_EQ(s.rate_hz, 1000.0);
}

TEST(ScenarioFile, EndMustFollowOnsetAndLieInTheScenario) {
  expect_error("[scenario]\nduration_s = 20\n[[fault]]\nnode = 2\nkind = \"dropout\"\nonset_s = 5\nend_s = 4\n", 7,
               {"key 'end_s'", "not after the onset"});
  expect_error("[scenario]\nduration_s = 20\n[[fault]]\nnode = 2\nkind = \"dropout\"\nonset_s = 5\nend_s = 21\n", 7,
               {"key 'end_s'", "after the end of the scenario"});
}

TEST(ScenarioFile, WrongTypeIsNamed) {
  expect_error("[scenario]\nduration_s = \"ten\"\n", 2, {"key 'duration_s'", "must be a number, not a string"});
  expect_error("[scenario]\nduration_s = 10\nnode_count = 7.5\n", 3,
               {"key 'node_count'", "must be an integer, not a float"});
}

TEST(ScenarioFile, MissingRequiredValuesAreNamed) {
  expect_error("[scenario]\nrate_hz = 100\n", 1, {"[scenario]", "key 'duration_s'", "is required"});
  expect_error("[scenario]\nduration_s = 10\n[[fault]]\nnode = 1\nkind = \"bias\"\nonset_s = 1\n", 3,
               {"[[fault]] #1", "key 'magnitude_mps2'", "is required"});
  try {
    parse_scenario("[motion]\nkind = \"static\"\n", "dir/test.toml");
    ADD_FAILURE() << "no error without [scenario]";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("[scenario]"), std::string::npos) << e.what();
  }
}

TEST(ScenarioFile, UnknownFaultKindListsTheKinds) {
  expect_error("[scenario]\nduration_s = 10\n[[fault]]\nnode = 1\nkind = \"wobble\"\nonset_s = 1\n", 5,
               {"key 'kind'", "'wobble' is not a fault", "intermittent"});
}

TEST(ScenarioFile, TomlSyntaxErrorHasItsLine) {
  expect_error("[scenario]\nduration_s = 10\nrate_hz = = 3\n", 3, {"TOML syntax"});
}

TEST(ScenarioFile, RankDeficientAxesAreRefused) {
  expect_error("[scenario]\nduration_s = 10\nnode_count = 4\naxes = [[1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 0, 0]]\n", 4,
               {"key 'axes'", "rank"});
  expect_error("[scenario]\nduration_s = 10\nnode_count = 4\naxes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", 4,
               {"key 'axes'", "3 axes for 4 nodes"});
}

TEST(ScenarioFile, ConfiguredAxesAreNormalised) {
  const Scenario s = scenario_from(
      "[scenario]\nduration_s = 10\nnode_count = 4\naxes = [[2, 0, 0], [0, 3, 0], [0, 0, 4], [1, 1, 1]]\n");
  EXPECT_DOUBLE_EQ(s.axes[0][0], 1.0);
  EXPECT_DOUBLE_EQ(s.axes[2][2], 1.0);
  EXPECT_NEAR(s.axes[3][1], 1.0 / std::sqrt(3.0), 1e-15);
}

TEST(ScenarioFile, APerNodeTableMayAppearOncePerNode) {
  expect_error("[scenario]\nduration_s = 10\n[[clocks.node]]\nnode = 3\n[[clocks.node]]\nnode = 3\n", 6,
               {"[[clocks.node]] #2", "node 3 has a [[clocks.node]] already"});
}

TEST(ScenarioFile, InconsistentBusValuesAreRefused) {
  expect_error("[scenario]\nduration_s = 10\n[bus]\nlatency_min_ms = 3\nlatency_max_ms = 2\n", 5,
               {"[bus]", "key 'latency_max_ms'", "below latency_min_ms"});
  expect_error("[scenario]\nduration_s = 10\n[[bus.event]]\nat_s = 1\nkind = \"error_passive\"\noff_for_s = 2\n", 6,
               {"[[bus.event]] #1", "key 'off_for_s'"});
  expect_error("[scenario]\nduration_s = 10\n[[bus.event]]\nat_s = 11\nkind = \"bus_off\"\n", 4,
               {"key 'at_s'", "after the end"});
  expect_error("[scenario]\nduration_s = 10\n[bus]\ndrop_rate = 1.0\n", 4, {"key 'drop_rate'", "outside [0, 1)"});
}

TEST(ScenarioFile, SinusoidAboveNyquistIsRefused) {
  expect_error(
      "[scenario]\nduration_s = 10\nrate_hz = 100\n[motion]\nkind = \"sinusoids\"\n[[motion.sinusoid]]\naxis = \"x\"\n"
      "amplitude_mps2 = 1\nfrequency_hz = 60\n",
      9, {"[[motion.sinusoid]] #1", "key 'frequency_hz'", "(0, 50)"});
}

TEST(ScenarioFile, DeclaredStatesMustMatchTheNodes) {
  expect_error("[scenario]\nduration_s = 10\n[expected]\nstates = [\"ok\", \"ok\"]\n", 4,
               {"key 'states'", "2 states for 7 nodes"});
  expect_error(
      "[scenario]\nduration_s = 10\nnode_count = 4\n[expected]\nstates = [\"ok\", \"ok\", \"ok\", \"broken\"]\n", 5,
      {"key 'states'", "\"stale\""});
}

class TrajectoryCsv : public ::testing::Test {
 protected:
  void TearDown() override {
    for (const char* name : {"bad.csv", "good.csv", "short.csv"}) std::remove(temp_path(name).c_str());
  }
  // A scenario in the temporary folder that names `csv_name` there.
  std::string scenario_with(const std::string& csv_name, double duration_s = 2.0) {
    return "[scenario]\nduration_s = " + std::to_string(duration_s) +
           "\n[motion]\nkind = \"trajectory\"\ntrajectory_csv = \"" + csv_name + "\"\n";
  }
  void expect_csv_error(const std::string& csv_text, int line, std::initializer_list<std::string> fragments) {
    const std::string csv = temp_path("bad.csv");
    write_file(csv, csv_text);
    try {
      parse_scenario(scenario_with(testing::temp_name("bad.csv")), ::testing::TempDir() + "s.toml");
      ADD_FAILURE() << "no error for:\n" << csv_text;
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), csv);
      EXPECT_EQ(e.line(), line) << e.what();
      for (const std::string& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
};

TEST_F(TrajectoryCsv, HeaderCommentsAndBlankLinesAreAccepted) {
  write_file(temp_path("good.csv"),
             "# recorded\ntime_s, fx, fy, fz\n\n0, 0, 0, 9.8\n1.0, 1, 2, 3\n2.5, +4, -5e-1, 6\n");
  const Scenario s = parse_scenario(scenario_with(testing::temp_name("good.csv")), ::testing::TempDir() + "s.toml");
  ASSERT_EQ(s.motion.trajectory.size(), 3U);
  EXPECT_EQ(s.motion.trajectory[2].time_s, 2.5);
  EXPECT_EQ(s.motion.trajectory[2].specific_force_mps2[1], -0.5);
  EXPECT_EQ(s.motion.trajectory_path, temp_path("good.csv"));
}

TEST_F(TrajectoryCsv, NonNumberNamesLineAndColumn) {
  expect_csv_error("time_s,fx,fy,fz\n0,0,0,9.8\n1,0,abc,9.8\n2,0,0,9.8\n", 3, {"column 3 (fy_mps2)", "'abc'"});
}

TEST_F(TrajectoryCsv, WrongFieldCountIsRefused) { expect_csv_error("0,0,0,9.8\n1,0,0\n2,0,0,9.8\n", 2, {"3 fields"}); }

TEST_F(TrajectoryCsv, TimeMustIncrease) {
  expect_csv_error("0,0,0,9.8\n1,0,0,9.8\n1,0,0,9.8\n2,0,0,9.8\n", 3, {"column 1 (time_s)", "does not increase"});
}

TEST_F(TrajectoryCsv, TextAfterTheHeaderIsNotASecondHeader) {
  expect_csv_error("time_s,fx,fy,fz\nt,x,y,z\n", 2, {"column 1 (time_s)"});
}

TEST_F(TrajectoryCsv, MustCoverTheScenario) {
  write_file(temp_path("short.csv"), "0,0,0,9.8\n1,0,0,9.8\n");
  try {
    parse_scenario(scenario_with(testing::temp_name("short.csv"), 5.0), ::testing::TempDir() + "s.toml");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("covers 0 to 1 s; the scenario needs 0 to 5 s"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("trajectory_csv"), std::string::npos) << e.what();
  }
}

TEST_F(TrajectoryCsv, MissingFileIsUnreadable) {
  EXPECT_THROW(parse_scenario(scenario_with(testing::temp_name("missing.csv")), ::testing::TempDir() + "s.toml"),
               ScenarioUnreadable);
}

TEST(ScenarioFileLoad, MissingScenarioFileIsUnreadable) {
  EXPECT_THROW(load_scenario("/nonexistent/rimu.toml"), ScenarioUnreadable);
}

}  // namespace
}  // namespace rimu::sim
