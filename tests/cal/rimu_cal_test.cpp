// rimu-cal on what rimu-sim simulates (tests/cal/static_known_noise.toml: five minutes at rest,
// a different white noise per node, a bias random walk on nodes 4-7), compared with the
// truth rimu-sim writes; and the executable's answers to bad input. Black-box: the public
// API of tools/cal and the rimu-cal executable.
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "tools/cal/calibration_report.hpp"

namespace rimu::cal {
namespace {

namespace fs = std::filesystem;

struct CommandRun {
  int status = -1;
  std::string out;
  std::string err;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("rimu-cal-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

CommandRun run(const std::string& args) {
  const fs::path dir = scratch_dir();
  const std::string cmd =
      std::string(RIMU_CAL_EXE) + " " + args + " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(dir / "out"), read_text(dir / "err")};
}

// The simulated log and its truth, made once for the suite.
class KnownNoise : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = scratch_dir();
    const std::string cmd = std::string(RIMU_SIM_EXE) + " " + RIMU_CAL_TEST_DIR + "/static_known_noise.toml -o " +
                            (dir_ / "static.log").string() + " --truth " + (dir_ / "truth.json").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    truth_ = nlohmann::json::parse(read_text(dir_ / "truth.json"));
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static const nlohmann::json& truth_node(int k) {
    for (const auto& n : truth_["nodes"]) {
      if (n["node"] == k) return n;
    }
    throw std::runtime_error("no node " + std::to_string(k) + " in the truth");
  }

  static inline fs::path dir_;
  static inline nlohmann::json truth_;
};

TEST_F(KnownNoise, SigmaOfEveryNodeWithinTenPercent) {
  const auto record = read_candump_record((dir_ / "static.log").string(), {}, {});
  const auto channels = calibrate(record, std::nullopt);
  ASSERT_EQ(channels.size(), 7U);
  for (const auto& c : channels) {
    const double sigma = truth_node(c.number)["sigma_mps2"].get<double>();
    EXPECT_NEAR(c.noise.white_sigma / sigma, 1.0, 0.10) << c.name;
    EXPECT_NEAR(c.rate_hz, 100.0, 0.1) << c.name;
  }
}

// The walk's tolerance: K is read from the points between the white/walk crossover and a
// tenth of the record (30 s); at the middle of that range (tau = T/20, 20 clusters) one
// point's deviation has a relative error of 1/sqrt(2 (20 - 1)) = 16 %, so +/- 35 % is about
// two of its sigmas. Where K is zero the fit must not claim one.
TEST_F(KnownNoise, RateRandomWalkWithinTheEstimatorsConfidence) {
  const auto channels = calibrate(read_candump_record((dir_ / "static.log").string(), {}, {}), std::nullopt);
  for (const auto& c : channels) {
    const double k = truth_node(c.number)["bias_walk_mps2_per_sqrt_s"].get<double>();
    if (k == 0.0) {
      EXPECT_FALSE(c.noise.random_walk.resolved) << c.name << " claims " << c.noise.random_walk.value;
    } else {
      ASSERT_TRUE(c.noise.random_walk.resolved) << c.name;
      EXPECT_NEAR(c.noise.random_walk.value / k, 1.0, 0.35) << c.name;
    }
  }
}

// White noise and a random walk alone make a minimum of sqrt(2 N K / sqrt(3)) at
// tau = sqrt(3) N / K (1-3 s here, 100-300 clusters of 30,000 samples: a point's relative
// error 4-6 %); +/- 20 % is three of those sigmas plus the 12-per-decade grid's step.
TEST_F(KnownNoise, BiasInstabilityIsTheMinimumTheModelPredicts) {
  const auto channels = calibrate(read_candump_record((dir_ / "static.log").string(), {}, {}), std::nullopt);
  for (const auto& c : channels) {
    const double k = truth_node(c.number)["bias_walk_mps2_per_sqrt_s"].get<double>();
    if (k == 0.0) {
      EXPECT_FALSE(c.noise.bias_instability.resolved) << c.name;
      continue;
    }
    const double n = truth_node(c.number)["sigma_mps2"].get<double>() / std::sqrt(100.0);
    const double floor = std::sqrt(2.0 * n * k / std::sqrt(3.0));
    ASSERT_TRUE(c.noise.bias_instability.resolved) << c.name;
    EXPECT_NEAR(c.noise.bias_instability.value * kFlickerFloorFactor / floor, 1.0, 0.20) << c.name;
  }
}

TEST_F(KnownNoise, TheExecutableWritesTheNodeSigmaLinesItPrints) {
  const fs::path toml = dir_ / "sigma.toml";
  const fs::path allan = dir_ / "allan.tsv";
  const CommandRun r = run((dir_ / "static.log").string() + " --toml " + toml.string() + " --allan " + allan.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string lines = read_text(toml);
  EXPECT_NE(r.out.find(lines), std::string::npos) << r.out;
  const std::regex node_line(R"(\[\[node\]\]\nid = (\d)\nsigma_mps2 = ([0-9.e-]+)\n)");
  int nodes = 0;
  for (std::sregex_iterator it(lines.begin(), lines.end(), node_line), end; it != end; ++it, ++nodes) {
    const int k = std::stoi((*it)[1]);
    EXPECT_NEAR(std::stod((*it)[2]) / truth_node(k)["sigma_mps2"].get<double>(), 1.0, 0.10) << "node " << k;
  }
  EXPECT_EQ(nodes, 7) << lines;
  EXPECT_NE(r.out.find("node 4   0x104"), std::string::npos) << r.out;
  const std::string table = read_text(allan);
  EXPECT_EQ(table.rfind("# tau_s\tnode 1\tnode 1 error", 0), 0U) << table.substr(0, 200);
  // The first tau is one sample at the measured rate (100 Hz and the nodes' clock drift).
  const std::string first_row = table.substr(table.find('\n') + 1);
  EXPECT_NEAR(std::stod(first_row.substr(0, first_row.find('\t'))), 0.01, 1e-5) << first_row.substr(0, 80);
}

TEST_F(KnownNoise, AWindowTooShortForTheWalkSaysSoWithAnUpperBound) {
  RecordWindow first_20_s;
  first_20_s.duration_s = 20.0;
  const auto channels = calibrate(read_candump_record((dir_ / "static.log").string(), {}, first_20_s), std::nullopt);
  EXPECT_FALSE(channels[6].noise.random_walk.resolved);  // node 7: K 5e-4, crossover ~3.5 s, tau max 2 s
  EXPECT_NEAR(channels[6].noise.white_sigma / 0.01, 1.0, 0.10);
}

TEST_F(KnownNoise, AWrongBaseIdNamesTheNodeAndTheIdentifiersSeen) {
  const CommandRun r = run((dir_ / "static.log").string() + " --base-id 0x300");
  EXPECT_EQ(r.status, 65);
  EXPECT_NE(r.err.find("no sample of node 1 (CAN ID 0x301)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0x101 ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is --base-id right?"), std::string::npos) << r.err;
}

TEST(RimuCal, BadInputIsNamedWithItsExitStatus) {
  const fs::path dir = scratch_dir();
  CommandRun r = run((dir / "absent.log").string());
  EXPECT_EQ(r.status, 66);
  EXPECT_NE(r.err.find("absent.log"), std::string::npos) << r.err;

  std::ofstream(dir / "bad.csv") << "time_s,fx,fy,fz\n0.0,1,2,3\n0.005,1,x,3\n";
  r = run((dir / "bad.csv").string());
  EXPECT_EQ(r.status, 65);
  EXPECT_NE(r.err.find("bad.csv:3: column 3: 'x' is not a finite number"), std::string::npos) << r.err;

  std::ofstream short_csv(dir / "short.csv");
  short_csv << "time_s,fx\n";
  for (int i = 0; i < 50; ++i) short_csv << i * 0.01 << "," << (i % 2) << "\n";
  short_csv.close();
  r = run((dir / "short.csv").string());
  EXPECT_EQ(r.status, 65);
  EXPECT_NE(r.err.find("fx: 50 samples, the Allan deviation needs at least 100"), std::string::npos) << r.err;

  std::ofstream(dir / "empty.log") << "# nothing\n";
  r = run((dir / "empty.log").string() + " --format candump");
  EXPECT_EQ(r.status, 65);
  EXPECT_NE(r.err.find("no CAN frame"), std::string::npos) << r.err;

  r = run((dir / "bad.csv").string() + " --base-id 0x900");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--base-id: '0x900' is not an 11-bit identifier"), std::string::npos) << r.err;
  r = run("--no-such-option x");
  EXPECT_EQ(r.status, 2);
  r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--toml"), std::string::npos);
  fs::remove_all(dir);
}

// A sinusoid (a rotor's vibration) on white noise: the curve falls faster than any noise.
TEST(RimuCal, AVibratingRecordIsFlaggedAsNotAtRest) {
  const fs::path dir = scratch_dir();
  std::ofstream csv(dir / "vibrating.csv");
  csv << "time_s,fx\n";
  for (int i = 0; i < 2000; ++i) csv << i * 0.005 << "," << 9.8 + 0.1 * std::sin(2.0 * M_PI * 23.0 * i * 0.005) << "\n";
  csv.close();
  const CommandRun r = run((dir / "vibrating.csv").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("WARNING: fx: the curve falls with slope"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST_F(KnownNoise, AStaticRecordIsNotFlagged) {
  const auto channels = calibrate(read_candump_record((dir_ / "static.log").string(), {}, {}), std::nullopt);
  for (const auto& c : channels) EXPECT_GT(c.noise.steepest_slope, kNotAtRestSlope) << c.name;
}

TEST(RimuCal, ACsvIsReadPerAxis) {
  const fs::path dir = scratch_dir();
  std::ofstream csv(dir / "axes.csv");
  csv << "time_s,fx,fy\n";
  unsigned state = 1;
  for (int i = 0; i < 4000; ++i) {
    // Two uniform draws per row from a small LCG: white, and +/-0.5 wide (sigma 0.2887).
    state = state * 1103515245U + 12345U;
    const double a = (state >> 8) / 16777216.0 - 0.5;
    state = state * 1103515245U + 12345U;
    const double b = (state >> 8) / 16777216.0 - 0.5;
    csv << i * 0.005 << "," << 9.8 + a << "," << 0.1 * b << "\n";
  }
  csv.close();
  const auto channels = calibrate(read_csv_record((dir / "axes.csv").string(), {}), std::nullopt);
  ASSERT_EQ(channels.size(), 2U);
  EXPECT_EQ(channels[0].name, "fx");
  EXPECT_NEAR(channels[0].rate_hz, 200.0, 0.01);
  EXPECT_NEAR(channels[0].noise.white_sigma / (1.0 / std::sqrt(12.0)), 1.0, 0.10);
  EXPECT_NEAR(channels[1].noise.white_sigma / (0.1 / std::sqrt(12.0)), 1.0, 0.10);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rimu::cal
