// Real-flight trajectories (docs/sim.md, "Real flights"): the axis mapping, the loop, the
// cubic interpolant, the nodes' output filter, and where real_data_csv is found.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

#include "sim_test_support.hpp"
#include "tools/sim/scenario_error.hpp"
#include "tools/sim/scenario_file.hpp"
#include "tools/sim/trajectory_csv.hpp"
#include "tools/sim/trajectory_shaping.hpp"

namespace rimu::sim {
namespace {

using testing::temp_name;
using testing::temp_path;
using testing::write_file;

// A CSV of f = (0, 0, 9.8 + a sin(2 pi f t)) on z, rows at rate_hz over [0, length_s].
std::string sine_csv(double frequency_hz, double amplitude, double rate_hz, double length_s) {
  std::ostringstream csv;
  csv.precision(17);
  const int rows = static_cast<int>(std::lround(length_s * rate_hz));
  for (int i = 0; i <= rows; ++i) {
    const double t = i / rate_hz;
    csv << t << ",0,0," << 9.8 + amplitude * std::sin(2.0 * std::numbers::pi * frequency_hz * t) << '\n';
  }
  return csv.str();
}

Scenario flight(const std::string& csv_text, const std::string& extra_motion, const std::string& sensors = "",
                double duration_s = 2.0) {
  write_file(temp_path("flight.csv"), csv_text);
  return parse_scenario("[scenario]\nduration_s = " + std::to_string(duration_s) +
                            "\n[motion]\nkind = \"trajectory\"\ntrajectory_csv = \"" + temp_name("flight.csv") +
                            "\"\n" + extra_motion + sensors,
                        ::testing::TempDir() + "s.toml");
}

// The largest |f_z - 9.8| over [from, to) as the scenario's own cursor reads it.
double amplitude_on_z(const Scenario& s, double from, double to) {
  TrajectoryCursor cursor(&s.motion.trajectory, s.motion.interpolation, s.motion.loop_period_s);
  double peak = 0.0;
  for (double t = from; t < to; t += 1e-4) peak = std::max(peak, std::abs(cursor.at(t)[2] - 9.8));
  return peak;
}

// The amplitude of the component at frequency_hz of f_z - 9.8 over [from, to), by projection
// (whole periods), so that images at other frequencies do not count.
double component_on_z(const Scenario& s, double frequency_hz, double from, double to) {
  TrajectoryCursor cursor(&s.motion.trajectory, s.motion.interpolation, s.motion.loop_period_s);
  double re = 0.0;
  double im = 0.0;
  int n = 0;
  for (double t = from; t < to; t += 1e-4, ++n) {
    const double v = cursor.at(t)[2] - 9.8;
    re += v * std::cos(2.0 * std::numbers::pi * frequency_hz * t);
    im += v * std::sin(2.0 * std::numbers::pi * frequency_hz * t);
  }
  return 2.0 * std::hypot(re, im) / n;
}

TEST(RealFlight, AxesMapASensorWithXUpIntoTheConesZUpFrame) {
  const Scenario s = flight("0,9.8,1,2\n3,9.8,1,2\n", "trajectory_axes = [\"y\", \"z\", \"x\"]\n");
  const auto& f = s.motion.trajectory.front().specific_force_mps2;
  EXPECT_EQ(f[0], 1.0);
  EXPECT_EQ(f[1], 2.0);
  EXPECT_EQ(f[2], 9.8);
  const Scenario flipped = flight("0,9.8,1,2\n3,9.8,1,2\n", "trajectory_axes = [\"-z\", \"y\", \"x\"]\n");
  EXPECT_EQ(flipped.motion.trajectory.front().specific_force_mps2[0], -2.0);
}

TEST(RealFlight, AMirrorImageOrARepeatedAxisIsRefused) {
  for (const char* axes : {"[\"x\", \"y\", \"-z\"]", "[\"y\", \"x\", \"z\"]", "[\"x\", \"x\", \"z\"]", "[\"x\", \"y\"]",
                           "[\"x\", \"y\", \"w\"]"}) {
    try {
      flight("0,0,0,9.8\n3,0,0,9.8\n", std::string("trajectory_axes = ") + axes + "\n");
      ADD_FAILURE() << axes << " accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("trajectory_axes"), std::string::npos) << e.what();
    }
  }
}

TEST(RealFlight, ALoopRepeatsTheFlightPastItsEnd) {
  const Scenario s = flight("0,0,0,9\n1,0,0,10\n2,0,0,11\n", "loop = \"seamless\"\n", "", 30.0);
  EXPECT_DOUBLE_EQ(s.motion.loop_period_s, 3.0);  // the last row, then the first a row spacing later
  TrajectoryCursor cursor(&s.motion.trajectory, s.motion.interpolation, s.motion.loop_period_s);
  EXPECT_DOUBLE_EQ(cursor.at(1.5)[2], 10.5);
  EXPECT_DOUBLE_EQ(cursor.at(2.5)[2], 10.0);  // half way back from the last row to the first
  EXPECT_NEAR(cursor.at(25.5)[2], 10.5, 1e-9);
  EXPECT_NEAR(cursor.at(4.5)[2], 10.5, 1e-9);  // after a wrap the cursor searches, it does not walk back
}

TEST(RealFlight, ALoopWithAGapCrossesItFromTheLandingToTheTakeOff) {
  const Scenario s = flight("0,0,0,9\n1,0,0,10\n2,0,0,11\n", "loop = \"gap\"\nloop_gap_s = 4.0\n", "", 30.0);
  EXPECT_DOUBLE_EQ(s.motion.loop_period_s, 6.0);
  TrajectoryCursor cursor(&s.motion.trajectory, s.motion.interpolation, s.motion.loop_period_s);
  EXPECT_DOUBLE_EQ(cursor.at(4.0)[2], 10.0);
  EXPECT_NEAR(cursor.at(13.0)[2], 10.0, 1e-9);
}

TEST(RealFlight, LoopKeysMustAgree) {
  EXPECT_THROW(flight("0,0,0,9\n3,0,0,9\n", "loop = \"forever\"\n"), ScenarioError);
  EXPECT_THROW(flight("0,0,0,9\n3,0,0,9\n", "loop = \"gap\"\n"), ScenarioError);
  EXPECT_THROW(flight("0,0,0,9\n3,0,0,9\n", "loop = \"seamless\"\nloop_gap_s = 1.0\n"), ScenarioError);
  EXPECT_THROW(flight("0,0,0,9\n3,0,0,9\n", "", "", 10.0), ScenarioError);  // no loop: must cover 10 s
}

TEST(RealFlight, TheOutputFilterIsAButterworthAtItsBandwidth) {
  // A 40 Hz filter: unity well below, -3 dB at 40, -12 dB per octave above (rows at 2 kHz, so
  // that the interpolant between them takes nothing away).
  const auto gain_at = [](double frequency_hz) {
    const Scenario s = flight(sine_csv(frequency_hz, 1.0, 2000.0, 3.0), "", "[sensors]\nbandwidth_hz = 40.0\n", 3.0);
    EXPECT_EQ(s.motion.interpolation, TrajectoryInterpolation::cubic);
    return amplitude_on_z(s, 1.0, 3.0);  // after the filter has forgotten its start
  };
  EXPECT_NEAR(gain_at(4.0), 1.0, 1e-3);
  EXPECT_NEAR(gain_at(40.0), 1.0 / std::numbers::sqrt2, 0.02);
  EXPECT_NEAR(gain_at(80.0), 1.0 / std::sqrt(17.0), 0.02);  // |H| = 1 / sqrt(1 + (f/fc)^4)
}

TEST(RealFlight, TheCubicInterpolantFollowsASmoothSignalFarBetterThanLinear) {
  // 20 Hz at 200 Hz rows: linear misses by up to A (2 pi f h)^2 / 8 = 0.049 A; the cubic by < 1 %.
  const Scenario linear = flight(sine_csv(20.0, 1.0, 200.0, 2.0), "");
  const Scenario cubic = flight(sine_csv(20.0, 1.0, 200.0, 2.0), "", "[sensors]\nbandwidth_hz = 500.0\n");
  TrajectoryCursor a(&linear.motion.trajectory, linear.motion.interpolation, 0.0);
  TrajectoryCursor b(&cubic.motion.trajectory, cubic.motion.interpolation, 0.0);
  double linear_error = 0.0;
  double cubic_error = 0.0;
  for (double t = 0.5; t < 1.5; t += 1e-4) {
    const double truth = 9.8 + std::sin(2.0 * std::numbers::pi * 20.0 * t);
    linear_error = std::max(linear_error, std::abs(a.at(t)[2] - truth));
    // The 500 Hz filter's own gain at 20 Hz is 1 - 1e-7; its phase lag is 0.9 ms, taken out here.
    const double lagged =
        9.8 + std::sin(2.0 * std::numbers::pi * 20.0 * (t - std::numbers::sqrt2 / (2.0 * std::numbers::pi * 500.0)));
    cubic_error = std::max(cubic_error, std::abs(b.at(t)[2] - lagged));
  }
  EXPECT_GT(linear_error, 0.04);
  EXPECT_LT(cubic_error, 0.01);
}

TEST(RealFlight, BetweenRowsAt200HzTheCubicKeepsLowFrequenciesAndDampsThoseNearNyquist) {
  // docs/sim.md quotes these gains: what the interpolant does to EuRoC's vibration near 100 Hz.
  const auto gain_at = [](double frequency_hz) {
    const Scenario s = flight(sine_csv(frequency_hz, 1.0, 200.0, 3.0), "", "[sensors]\nbandwidth_hz = 500.0\n", 3.0);
    return component_on_z(s, frequency_hz, 1.0, 3.0);
  };
  EXPECT_NEAR(gain_at(25.0), 0.996, 0.005);
  EXPECT_NEAR(gain_at(50.0), 0.94, 0.01);
  EXPECT_NEAR(gain_at(80.0), 0.72, 0.01);
}

TEST(RealFlight, AFilteredLoopIsSeamless) {
  const Scenario s =
      flight(sine_csv(1.0, 1.0, 200.0, 2.0), "loop = \"seamless\"\n", "[sensors]\nbandwidth_hz = 10.0\n", 60.0);
  TrajectoryCursor cursor(&s.motion.trajectory, s.motion.interpolation, s.motion.loop_period_s);
  const double period = s.motion.loop_period_s;
  EXPECT_NEAR(cursor.at(period - 1e-4)[2], cursor.at(period + 1e-4)[2], 2e-3);
  EXPECT_NEAR(cursor.at(0.3)[2], cursor.at(0.3 + 7.0 * period)[2], 1e-9);
}

TEST(RealFlight, TheOutputFilterNeedsATrajectory) {
  try {
    parse_scenario("[scenario]\nduration_s = 1\n[sensors]\nbandwidth_hz = 40.0\n", "s.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("bandwidth_hz"), std::string::npos) << e.what();
  }
}

TEST(RealFlight, RealDataIsFoundThroughTheRealDataFolderOrNamedWhenMissing) {
  const std::string text =
      "[scenario]\nduration_s = 2\n[motion]\nkind = \"trajectory\"\nreal_data_csv = \"imu/f.csv\"\n";
  try {
    parse_scenario(text, "s.toml");
    ADD_FAILURE() << "accepted without a real-data folder";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("RIMU_REAL_DATA_DIR"), std::string::npos) << e.what();
  }
  std::filesystem::create_directories(::testing::TempDir() + "real/imu");
  write_file(::testing::TempDir() + "real/imu/f.csv", "0,0,0,9.8\n3,0,0,9.8\n");
  ScenarioOverrides o;
  o.real_data_dir = ::testing::TempDir() + "real";
  const Scenario s = parse_scenario(text, "s.toml", o);
  EXPECT_EQ(s.motion.trajectory.size(), 2U);
  o.real_data_dir = ::testing::TempDir() + "nowhere";
  EXPECT_THROW(parse_scenario(text, "s.toml", o), ScenarioUnreadable);
}

TEST(RealFlight, TheEuRoCFlightMappedStandsOnTheConesZ) {
  // The library's mapping of the real recording (tests/scenarios/flights/): at rest before the
  // take-off and on the ground after the landing, f is about g and mostly on z (the recording's
  // own mounting tilt of about 20 degrees stays in it). Missing shared/ fails here, naming it.
  ScenarioOverrides o;
  o.real_data_dir = RIMU_REAL_DATA_DIR;
  const Scenario s = parse_scenario(
      "[scenario]\nduration_s = 135\n[motion]\nkind = \"trajectory\"\n"
      "real_data_csv = \"imu/euroc_MH_03_medium_fxyz.csv\"\ntrajectory_axes = [\"y\", \"z\", \"x\"]\n"
      "[sensors]\nbandwidth_hz = 10.0\n",
      "s.toml", o);
  TrajectoryCursor cursor(&s.motion.trajectory, s.motion.interpolation, s.motion.loop_period_s);
  for (const double t : {0.5, 1.0, 134.5}) {
    const std::array<double, 3> f = cursor.at(t);
    EXPECT_NEAR(std::hypot(f[0], f[1], f[2]), kStandardGravity_mps2, 0.3) << t;
    EXPECT_GT(f[2], 0.9 * kStandardGravity_mps2) << t;
  }
}

}  // namespace
}  // namespace rimu::sim
