// rimu-sim's command line: exit statuses (docs/sim.md), messages that name the problem, and
// outputs that appear whole or not at all.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/sim/command_line.hpp"
#include "sim_test_support.hpp"

namespace rimu::sim {
namespace {

using testing::file_exists;
using testing::read_file;
using testing::temp_path;
using testing::write_file;

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

Result run(std::vector<std::string> args) {
  args.insert(args.begin(), "rimu-sim");
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out;
  std::ostringstream err;
  Result r;
  r.status = run_rimu_sim(static_cast<int>(args.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

const char* const kGood =
    "[scenario]\nduration_s = 2\nseed = 5\n[[fault]]\nnode = 2\nkind = \"bias\"\nonset_s = 1\nmagnitude_mps2 = 0.1\n";

class SimCommandLine : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = temp_path("cli_good.toml");
    write_file(scenario_, kGood);
    log_ = temp_path("cli.log");
    truth_ = temp_path("cli.json");
    slcan_ = temp_path("cli.slcan");
    for (const std::string& p : {log_, truth_, slcan_}) std::remove(p.c_str());
  }
  void TearDown() override {
    // Everything this test made, by its unique prefix.
    for (const auto& entry : std::filesystem::directory_iterator(::testing::TempDir())) {
      if (entry.path().filename().string().rfind(testing::temp_name(""), 0) == 0) std::filesystem::remove(entry.path());
    }
  }
  std::string scenario_;
  std::string log_;
  std::string truth_;
  std::string slcan_;
};

TEST_F(SimCommandLine, WritesTheLogTruthAndSlcanStream) {
  const Result r = run({scenario_, "-o", log_, "--truth", truth_, "--slcan", slcan_});
  ASSERT_EQ(r.status, kExitOk) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string log = read_file(log_);
  EXPECT_EQ(log.rfind("(1700000000.", 0), 0U);
  EXPECT_NE(log.find(" can0 102#"), std::string::npos);
  const nlohmann::json truth = nlohmann::json::parse(read_file(truth_));
  EXPECT_EQ(truth["scenario"]["seed"], 5);
  EXPECT_EQ(truth["nodes"][1]["expected"]["state"], "faulty");
  EXPECT_EQ(truth["log"]["frames"], std::count(log.begin(), log.end(), '\n'));
  const std::string slcan = read_file(slcan_);
  EXPECT_EQ(slcan.rfind("t10", 0), 0U);
  EXPECT_EQ(std::count(slcan.begin(), slcan.end(), '\r'), std::count(log.begin(), log.end(), '\n'));
  // Without --slcan-timestamps: "t" + 3 + 1 + 16 digits.
  EXPECT_EQ(slcan.find('\r'), 21U);
  // No temporary file is left beside the outputs.
  for (const auto& entry : std::filesystem::directory_iterator(::testing::TempDir())) {
    const std::string p = entry.path().string();
    if (p.find(testing::temp_name("")) == std::string::npos) continue;  // not this test's
    EXPECT_EQ(p.find(".rimu-sim-"), std::string::npos) << p;
  }
}

TEST_F(SimCommandLine, SlcanTimestampsAddFourDigits) {
  ASSERT_EQ(run({scenario_, "-o", log_, "--slcan", slcan_, "--slcan-timestamps"}).status, kExitOk);
  EXPECT_EQ(read_file(slcan_).find('\r'), 25U);
}

TEST_F(SimCommandLine, SeedDecidesTheOutput) {
  ASSERT_EQ(run({scenario_, "-o", log_}).status, kExitOk);
  const std::string first = read_file(log_);
  ASSERT_EQ(run({scenario_, "-o", log_}).status, kExitOk);
  EXPECT_EQ(read_file(log_), first);
  ASSERT_EQ(run({scenario_, "-o", log_, "--seed", "5"}).status, kExitOk);
  EXPECT_EQ(read_file(log_), first);  // the scenario's own seed is 5
  ASSERT_EQ(run({scenario_, "-o", log_, "--seed", "6"}).status, kExitOk);
  EXPECT_NE(read_file(log_), first);
}

TEST_F(SimCommandLine, OverridesChangeDurationAndRate) {
  ASSERT_EQ(run({scenario_, "-o", log_, "--truth", truth_, "--duration-s", "3", "--rate-hz", "1000"}).status, kExitOk);
  const nlohmann::json truth = nlohmann::json::parse(read_file(truth_));
  EXPECT_EQ(truth["scenario"]["duration_s"], 3.0);
  EXPECT_EQ(truth["scenario"]["rate_hz"], 1000.0);
  EXPECT_NEAR(truth["log"]["frames"].get<double>(), 21'000.0, 10.0);
}

TEST_F(SimCommandLine, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run({}).status, kExitUsage);
  EXPECT_EQ(run({scenario_, "--bogus"}).status, kExitUsage);
  const Result no_output = run({scenario_});
  EXPECT_EQ(no_output.status, kExitUsage);
  EXPECT_NE(no_output.err.find("-o LOG is required"), std::string::npos) << no_output.err;
  EXPECT_EQ(run({scenario_, "-o", log_, "--rate-hz", "5"}).status, kExitUsage);
  EXPECT_EQ(run({scenario_, "-o", log_, "--seed", "-1"}).status, kExitUsage);
  EXPECT_FALSE(file_exists(log_));
  EXPECT_EQ(run({"--help"}).status, kExitOk);
}

TEST_F(SimCommandLine, OutputsMustBeDistinctFilesAndNotTheScenario) {
  const Result twice = run({scenario_, "-o", log_, "--truth", log_});
  EXPECT_EQ(twice.status, kExitUsage);
  EXPECT_NE(twice.err.find("-o and --truth are the same file"), std::string::npos) << twice.err;
  EXPECT_EQ(run({scenario_, "-o", scenario_}).status, kExitUsage);
  EXPECT_EQ(read_file(scenario_), kGood);
  EXPECT_EQ(run({scenario_, "-o", "-", "--slcan", "-"}).status, kExitUsage);
  EXPECT_FALSE(file_exists(log_));
}

TEST_F(SimCommandLine, CheckReadsTheScenarioAndWritesNothing) {
  const Result r = run({scenario_, "--check", "-o", log_});
  EXPECT_EQ(r.status, kExitOk) << r.err;
  EXPECT_NE(r.out.find(": ok: "), std::string::npos) << r.out;
  EXPECT_FALSE(file_exists(log_));
}

TEST_F(SimCommandLine, BadScenarioExitsWithDataErrorAndWritesNothing) {
  const std::string bad = temp_path("cli_bad.toml");
  write_file(bad, "[scenario]\nduration_s = 10\n[[fault]]\nnode = 9\nkind = \"stuck\"\nonset_s = 1\n");
  write_file(log_, "an older log\n");
  const Result r = run({bad, "-o", log_, "--truth", truth_, "--slcan", slcan_});
  EXPECT_EQ(r.status, kExitDataError);
  EXPECT_NE(r.err.find(bad + ":4: [[fault]] #1, key 'node': node 9 does not exist"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(log_), "an older log\n");  // untouched
  EXPECT_FALSE(file_exists(truth_));
  EXPECT_FALSE(file_exists(slcan_));
}

TEST_F(SimCommandLine, BadTrajectoryCsvExitsWithDataErrorNamingTheCsvLine) {
  write_file(temp_path("cli_bad.csv"), "0,0,0,9.8\n1,0,x,9.8\n");
  const std::string s = temp_path("cli_traj.toml");
  write_file(s, "[scenario]\nduration_s = 1\n[motion]\nkind = \"trajectory\"\ntrajectory_csv = \"" +
                    testing::temp_name("cli_bad.csv") + "\"\n");
  const Result r = run({s, "-o", log_});
  EXPECT_EQ(r.status, kExitDataError);
  EXPECT_NE(r.err.find(testing::temp_name("cli_bad.csv") + ":2: column 3 (fy_mps2)"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(log_));
}

TEST_F(SimCommandLine, MissingScenarioExitsWithNoInput) {
  const Result r = run({temp_path("does_not_exist.toml"), "-o", log_});
  EXPECT_EQ(r.status, kExitNoInput);
  EXPECT_NE(r.err.find("does_not_exist.toml: cannot open"), std::string::npos) << r.err;
}

TEST_F(SimCommandLine, UnwritableOutputExitsWithCantCreateAndLeavesNoOtherOutput) {
  const Result r = run({scenario_, "-o", log_, "--truth", "/nonexistent-dir/truth.json"});
  EXPECT_EQ(r.status, kExitCantCreate);
  EXPECT_NE(r.err.find("/nonexistent-dir/truth.json: cannot create"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(log_));
}

TEST_F(SimCommandLine, NonRegularTargetsAreWrittenInPlace) {
  EXPECT_EQ(run({scenario_, "-o", "/dev/null", "--truth", truth_}).status, kExitOk);
  EXPECT_TRUE(file_exists("/dev/null"));
  EXPECT_TRUE(file_exists(truth_));
}

// The real executable, for what only a process shows: its exit status and standard output.
TEST(SimExecutable, WritesTheLogToStandardOutputAndExitsWithItsStatus) {
  const std::string s = temp_path("exe.toml");
  write_file(s, kGood);
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen((std::string(RIMU_SIM_EXE) + " " + s + " -o -").c_str(), "r"),
                                             ::pclose);
  ASSERT_TRUE(pipe);
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
  const int status = ::pclose(pipe.release());
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NEAR(static_cast<double>(std::count(out.begin(), out.end(), '\n')), 1400.0, 7.0);
  const std::string bad = temp_path("exe_bad.toml");
  write_file(bad, "[scenario]\nduration_s = -1\n");
  const int bad_status = std::system((std::string(RIMU_SIM_EXE) + " " + bad + " -o /dev/null 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(bad_status), kExitDataError);
  const int usage_status = std::system((std::string(RIMU_SIM_EXE) + " 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(usage_status), kExitUsage);
  std::remove(s.c_str());
  std::remove(bad.c_str());
}

}  // namespace
}  // namespace rimu::sim
