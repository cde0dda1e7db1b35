// `rimud --replay` of the real candump logs of ../shared/real-data/candump/ (other people's
// buses and writers): each replays with the frame count its README gives, counts the frames
// that are no sensor node's as ignored, and the one in candump's screen format is refused
// with exit 65 and a hint saying so.

#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <ostream>
#include <string>

#include "rimud_process.hpp"

namespace {

using rimu::test::run_process;

const std::string kRimudPath = RIMUD_BINARY;
const std::string kCandumpDir = std::string(RIMU_REAL_DATA_DIR) + "/candump";

struct RealLog {
  const char* file;
  int frames;  // the README's count
};

// The README's table, every row of it.
constexpr RealLog kLogs[] = {
    {"eldominio_ralliart_wentuptothirdsmalldrive.log", 80269},
    {"eldominio_civic8th_2revlog.log", 7197},
    {"eldominio_evox_moteccan.log", 537},
    {"canboat_candumpSample3.txt", 2368},
    {"canboat_actisense-522.candump.log", 106},
    {"canboat_candump-fast-cr.txt", 23},
    {"icsim_sample-can.log", 6158},
    {"savvycan_examples_candump.log", 12974},
    {"derived_pythoncan_logfile_asc.log", 20},
    {"derived_pythoncan_canfd_asc.log", 5},
};

void PrintTo(const RealLog& log, std::ostream* os) { *os << log.file; }

class RealLogs : public ::testing::TestWithParam<RealLog> {};

TEST(RealLogsFolder, IsThere) {
  // Missing data fails, never skips: CI has shared/ beside the clone (RIMU_REAL_DATA_DIR).
  ASSERT_TRUE(std::filesystem::is_directory(kCandumpDir)) << kCandumpDir << " is missing";
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kCandumpDir)) files += entry.is_regular_file() ? 1U : 0U;
  EXPECT_EQ(files, std::size(kLogs) + 1) << "a log was added to or removed from " << kCandumpDir
                                         << ": update this test's table";
}

TEST_P(RealLogs, ReplayWithTheReadmeFrameCount) {
  const RealLog& log = GetParam();
  const std::string path = kCandumpDir + "/" + log.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const auto r = run_process({kRimudPath, "--replay", path, "--speed", "max"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.err.find(" " + std::to_string(log.frames) + " frames, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" 0 malformed lines"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" frames ignored"), std::string::npos) << r.err;
  EXPECT_FALSE(r.out.empty());  // at least the final HEALTH line
}

INSTANTIATE_TEST_SUITE_P(Readme, RealLogs, ::testing::ValuesIn(kLogs),
                         [](const ::testing::TestParamInfo<RealLog>& test) {
                           std::string name = test.param.file;
                           for (char& c : name) {
                             if (std::isalnum(static_cast<unsigned char>(c)) == 0) c = '_';
                           }
                           return name;
                         });

TEST(RealLogsIgnored, ForeignFramesOnNodeIdentifiersAreNamed) {
  // The README: the Ralliart drive has 0x101 frames with DLC 1 (a foreign ECU on node 1's
  // identifier); SavvyCAN's has 8-byte frames on 0x102 and 0x106 that are not sensor nodes.
  const auto ralliart = run_process(
      {kRimudPath, "--replay", kCandumpDir + "/eldominio_ralliart_wentuptothirdsmalldrive.log", "--speed", "max"});
  ASSERT_EQ(ralliart.exit_status, 0) << ralliart.err;
  EXPECT_NE(ralliart.err.find("with a node's ID but a DLC other than 8"), std::string::npos) << ralliart.err;
  EXPECT_NE(ralliart.err.find("with no node's ID"), std::string::npos) << ralliart.err;
  const auto actisense =
      run_process({kRimudPath, "--replay", kCandumpDir + "/canboat_actisense-522.candump.log", "--speed", "max"});
  ASSERT_EQ(actisense.exit_status, 0) << actisense.err;
  EXPECT_NE(actisense.err.find("106 frames ignored (106 with 29-bit IDs)"), std::string::npos) << actisense.err;
}

TEST(RealLogsRefused, ScreenFormatExits65WithAHint) {
  const std::string path = kCandumpDir + "/canboat_candumpSample2_screenformat.txt";
  const auto r = run_process({kRimudPath, "--replay", path, "--speed", "max"});
  EXPECT_EQ(r.exit_status, 65) << r.err;
  EXPECT_NE(r.err.find("no candump log line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("candump's screen format"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("candump -L"), std::string::npos) << r.err;
  // The first refused line is quoted, with its number (lines 1-6 are comments).
  EXPECT_NE(r.err.find("screenformat.txt:7: "), std::string::npos) << r.err;
}

}  // namespace
