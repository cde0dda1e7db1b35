#include "tools/mc/command_line.hpp"

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace rimu::mc {
namespace {

struct Outcome {
  int status;
  std::string out;
  std::string err;
};

Outcome run(std::vector<std::string> args) {
  args.insert(args.begin(), "rimu-mc");
  std::ostringstream out;
  std::ostringstream err;
  const int status = run_command_line(args, out, err);
  return {status, out.str(), err.str()};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> result;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) result.push_back(field);
  return result;
}

// Every row has the header's column count, and the header has the contract's columns.
void expect_csv(const std::string& text, const std::vector<std::string>& required, std::size_t rows) {
  const auto all = lines(text);
  ASSERT_EQ(all.size(), rows + 1) << text;
  const auto header = fields(all[0]);
  for (const std::string& column : required) {
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << "missing column " << column;
  }
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_EQ(fields(all[i]).size(), header.size()) << all[i];
}

int column(const std::string& header_line, const std::string& name) {
  const auto header = fields(header_line);
  return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
}

TEST(CommandLine, Table2CsvHasTheContractColumnsAndCountsThatSumToTrials) {
  const Outcome r = run({"table2", "--paper", "--trials", "300", "--csv"});
  ASSERT_EQ(r.status, kExitOk) << r.err;
  EXPECT_TRUE(r.err.empty());
  expect_csv(r.out, {"pair", "trials", "fault1", "fault2", "fault3", "none", "unclassified"}, 6);
  const auto all = lines(r.out);
  EXPECT_EQ(fields(all[1])[static_cast<std::size_t>(column(all[0], "pair"))], "1-2");
  for (std::size_t i = 1; i < all.size(); ++i) {
    const auto f = fields(all[i]);
    long sum = 0;
    for (const char* name : {"fault1", "fault2", "fault3", "none", "unclassified"}) {
      sum += std::stol(f[static_cast<std::size_t>(column(all[0], name))]);
    }
    EXPECT_EQ(sum, 300) << all[i];  // n = 7 never yields not_isolable or insufficient_sensors
  }
}

TEST(CommandLine, Table3ColumnSumsMatchTable2OfTheSameTrials) {
  const Outcome t2 = run({"table2", "--paper", "--trials", "300", "--csv", "--fn", "6"});
  const Outcome t3 = run({"table3", "--paper", "--trials", "300", "--csv", "--fn", "6"});
  ASSERT_EQ(t2.status, kExitOk);
  ASSERT_EQ(t3.status, kExitOk);
  expect_csv(t3.out, {"pair", "trials", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "pair_isolated"}, 6);
  const auto a = lines(t2.out);
  const auto b = lines(t3.out);
  for (std::size_t i = 1; i < a.size(); ++i) {
    const auto fa = fields(a[i]);
    const auto fb = fields(b[i]);
    long isolations = 0;
    for (int k = 1; k <= 7; ++k)
      isolations +=
          std::stol(fb[static_cast<std::size_t>(column(b[0], std::string(1, 's').append(std::to_string(k))))]);
    auto count = [&](const char* name) { return std::stol(fa[static_cast<std::size_t>(column(a[0], name))]); };
    EXPECT_EQ(isolations, count("fault1") + 2 * (count("fault2") + count("fault3"))) << a[i];
  }
}

TEST(CommandLine, SweepCsvHasOneRowPerMethodAndFn) {
  const Outcome r = run({"sweep", "--pair", "1-4", "--fn", "1:10", "--trials", "100", "--csv"});
  ASSERT_EQ(r.status, kExitOk) << r.err;
  expect_csv(
      r.out,
      {"method", "pair", "fn", "trials", "detected", "fault1", "fault2", "fault3", "isolated_first", "isolated_pair"},
      20);
  const Outcome single = run({"sweep", "--pair", "1", "--fn", "2:4", "--trials", "100", "--csv", "--method", "psa"});
  ASSERT_EQ(single.status, kExitOk) << single.err;
  expect_csv(single.out, {"method", "pair"}, 3);
  EXPECT_NE(single.out.find("psa,1,2,100,"), std::string::npos) << single.out;
}

TEST(CommandLine, FalseAlarmCsvHasARowPerMethod) {
  const Outcome r = run({"false-alarm", "--trials", "500", "--csv"});
  ASSERT_EQ(r.status, kExitOk) << r.err;
  expect_csv(r.out, {"method", "trials", "any_isolated", "detected"}, 3);
}

TEST(CommandLine, OutputDependsOnTheSeedAndNotOnTheThreadCount) {
  const std::vector<std::string> base{"sweep", "--pair", "1-2", "--fn", "4:6", "--trials", "1500", "--csv", "--paper"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  };
  const Outcome one = with({"--threads", "1"});
  const Outcome two = with({"--threads", "2"});
  const Outcome again = with({"--threads", "2"});
  const Outcome other_seed = with({"--threads", "2", "--seed", "12345"});
  ASSERT_EQ(one.status, kExitOk);
  EXPECT_EQ(one.out, two.out);
  EXPECT_EQ(two.out, again.out);
  EXPECT_NE(two.out, other_seed.out);
}

TEST(CommandLine, ReadableTablesNameTheirSettings) {
  const Outcome r = run({"table2", "--paper", "--trials", "200"});
  ASSERT_EQ(r.status, kExitOk) << r.err;
  EXPECT_NE(r.out.find("paper preset"), std::string::npos);
  EXPECT_NE(r.out.find("false-alarm probability 0.08"), std::string::npos);
  EXPECT_NE(r.out.find("[9869]"), std::string::npos) << "the paper's counts stand beside ours";
  EXPECT_NE(r.out.find("1-7"), std::string::npos);
}

TEST(CommandLine, ExplicitOptionsOverrideThePreset) {
  const Outcome r = run({"table2", "--paper", "--pfa", "0.02", "--trials", "50"});
  ASSERT_EQ(r.status, kExitOk) << r.err;
  EXPECT_NE(r.out.find("false-alarm probability 0.02"), std::string::npos);
}

TEST(CommandLine, HelpGoesToStdoutWithStatusZero) {
  const Outcome r = run({"sweep", "--help"});
  EXPECT_EQ(r.status, kExitOk);
  EXPECT_NE(r.out.find("--pair"), std::string::npos);
  EXPECT_TRUE(r.err.empty());
}

struct BadArguments {
  std::vector<std::string> args;
  std::string message;  // must appear in the error line
};

class CommandLineRejects : public ::testing::TestWithParam<BadArguments> {};

TEST_P(CommandLineRejects, WithStatusTwoAOneLineErrorAndUsageAndNoOutput) {
  const Outcome r = run(GetParam().args);
  EXPECT_EQ(r.status, kExitUsage);
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto err = lines(r.err);
  ASSERT_GE(err.size(), 2U);
  EXPECT_EQ(err[0].rfind("rimu-mc: error: ", 0), 0U) << err[0];
  EXPECT_NE(err[0].find(GetParam().message), std::string::npos) << err[0];
  EXPECT_NE(r.err.find("usage: rimu-mc"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    BadInput, CommandLineRejects,
    ::testing::Values(
        BadArguments{{}, "no command"}, BadArguments{{"tabel2"}, "unknown command 'tabel2'"},
        BadArguments{{"table2", "--bogus"}, "--bogus"}, BadArguments{{"table2", "--pfa", "0"}, "--pfa '0'"},
        BadArguments{{"table2", "--pfa", "1"}, "--pfa '1'"}, BadArguments{{"table2", "--pfa", "abc"}, "--pfa 'abc'"},
        BadArguments{{"table2", "--t2", "-1"}, "--t2 '-1'"}, BadArguments{{"table2", "--sigma", "0"}, "--sigma '0'"},
        BadArguments{{"table2", "--motion", "-0.1"}, "--motion '-0.1'"},
        BadArguments{{"table2", "--misalignment", "-1"}, "--misalignment '-1'"},
        BadArguments{{"table2", "--imu-seed", "x"}, "--imu-seed 'x'"},
        BadArguments{{"table2", "--signs", "both"}, "--signs 'both'"},
        BadArguments{{"table2", "--method", "lsq"}, "--method 'lsq'"},
        BadArguments{{"table2", "--trials", "0"}, "--trials '0'"},
        BadArguments{{"table2", "--trials", "ten"}, "--trials 'ten'"},
        BadArguments{{"table2", "--threads", "0"}, "--threads '0'"},
        BadArguments{{"table2", "--seed", "-4"}, "--seed '-4'"}, BadArguments{{"table2", "--fn", "x"}, "--fn 'x'"},
        BadArguments{{"sweep"}, "--pair"}, BadArguments{{"sweep", "--pair", "1-9"}, "--pair '1-9'"},
        BadArguments{{"sweep", "--pair", "12"}, "--pair '12'"},
        BadArguments{{"sweep", "--pair", "1-2", "--fn", "10:1"}, "--fn '10:1'"},
        BadArguments{{"false-alarm", "--fn", "3"}, "--fn"}, BadArguments{{"report"}, "--template"}));

}  // namespace
}  // namespace rimu::mc
