// guess_log_format: each format a CAN log comes in, from lines of it as its writer makes them.
#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "replay/candump/log_format_guess.hpp"

namespace rimu::replay {
namespace {

LogFormat guess(const std::vector<std::string_view>& lines) { return guess_log_format(lines).format; }

TEST(LogFormatGuess, CandumpScreenFormat) {
  // candump can0 (no -l), with and without -ta timestamps.
  EXPECT_EQ(guess({"  can0  09F8027F   [8]  00 FC FF FF 00 00 FF FF", "  can0  123   [2]  01 02"}),
            LogFormat::candump_screen);
  EXPECT_EQ(guess({" (1700000000.000100)  vcan0  101   [8]  0A 1B 2C 3D 4E 5F 60 01"}), LogFormat::candump_screen);
  const LogFormatGuess g = guess_log_format(std::vector<std::string_view>{"  can0  123   [0] "});
  EXPECT_NE(std::string(g.hint).find("candump -L"), std::string::npos) << g.hint;
}

TEST(LogFormatGuess, DamagedCandumpLog) {
  EXPECT_EQ(guess({"(1700000000.5) can0 101#00", "(1700000000.000001) can0 1G1#00"}), LogFormat::candump_damaged);
}

TEST(LogFormatGuess, VectorAsc) {
  EXPECT_EQ(guess({"date Sam Sep 30 15:06:13.191 2017", "base hex  timestamps absolute",
                   "   0.015991 CAN 1 Status:chip status error active",
                   "   1.015991 1  123             Rx   d 8 01 02 03 04 05 06 07 08"}),
            LogFormat::vector_asc);
  EXPECT_NE(
      std::string(guess_log_format(std::vector<std::string_view>{"base hex  timestamps absolute"}).hint).find("asc2log"),
      std::string::npos);
}

TEST(LogFormatGuess, SlcanAscii) {
  EXPECT_EQ(guess({"t10180A1B2C3D4E5F6001", "t10280A1B2C3D4E5F60011A2B", "T123456782DEAD", "r1230"}),
            LogFormat::slcan_ascii);
}

TEST(LogFormatGuess, CsvTrcJson) {
  EXPECT_EQ(guess({"timestamp,arbitration_id,extended,remote,error,dlc,data", "0.0,0x101,0,0,0,8,AAECAw=="}),
            LogFormat::csv);
  EXPECT_EQ(guess({";$FILEVERSION=1.1", ";$STARTTIME=43882.5"}), LogFormat::pcan_trc);
  EXPECT_EQ(guess({"{\"class\":\"STATS\"}"}), LogFormat::json);
}

TEST(LogFormatGuess, BinaryData) {
  const std::string pcap("\xd4\xc3\xb2\xa1\x02\x00\x04\x00\x00\x00", 10);
  EXPECT_EQ(guess({pcap}), LogFormat::binary);
  // The reader keeps no text of a line past its length limit: no newline for 4 kB is binary.
  EXPECT_EQ(guess({"", ""}), LogFormat::binary);
}

TEST(LogFormatGuess, AnythingElseIsUnknownText) {
  EXPECT_EQ(guess({"hello", "world"}), LogFormat::unknown_text);
  EXPECT_EQ(guess({}), LogFormat::unknown_text);
  // The majority decides: one header line does not make a screen log ASC.
  EXPECT_EQ(guess({"date today", "  can0  123   [1]  01", "  can0  124   [1]  02"}), LogFormat::candump_screen);
}

}  // namespace
}  // namespace rimu::replay
