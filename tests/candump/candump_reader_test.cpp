// Black-box: streaming whole logs through CandumpReader and CandumpWriter.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "replay/candump/candump_reader.hpp"
#include "replay/candump/candump_writer.hpp"

namespace rimu::replay {
namespace {

struct Read {
  std::int64_t time_ns;
  std::string interface;
  CanFrame frame;
  std::uint64_t line;
};

std::vector<Read> read_all(CandumpReader& reader) {
  std::vector<Read> out;
  CandumpRecord r;
  while (reader.next(r)) out.push_back({r.time_ns, std::string(r.interface), r.frame, r.line_number});
  return out;
}

// A log as candump 2020.11 writes it for `candump -l -d can0 vcan10`, with a few lines a human
// or a broken disk added.
const char* const kRecorded =
    "(1700000000.000100)  can0 101#0A1B2C3D4E5F6001\n"
    "(1700000000.000200)  can0 102#40420F0000000002\n"
    "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)\n"
    "(1700000000.000300) vcan10 12345678#DEADBEEF\n"
    "(1700000000.000400)  can0 123#R\n"
    "# operator: sensor 3 unplugged here\n"
    "(1700000000.000500)  can0 20000040#0000000000000000\n"
    "\n"
    "(1700000000.000600) vcan10 123##1112233445566778899AABB\n"
    "(1700000000.0007)  can0 101#00\n"
    "(1700000000.000800)  can0 101#0A1B2C3D4E5F60Z1\n"
    "DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 3)\n"
    "(1700000000.000900)  can0 107#00000080000000FF\n";

TEST(CandumpReader, ReadsEveryKindAndReportsGarbageByLine) {
  std::istringstream in(kRecorded);
  CandumpReader reader(in, "bench.log");
  const std::vector<Read> frames = read_all(reader);
  ASSERT_EQ(frames.size(), 7U);
  EXPECT_EQ(frames[0].time_ns, 1'700'000'000'000'100'000);
  EXPECT_EQ(frames[0].interface, "can0");
  EXPECT_EQ(frames[0].frame.id, 0x101U);
  EXPECT_EQ(frames[0].line, 1U);
  EXPECT_EQ(frames[2].interface, "vcan10");
  EXPECT_TRUE(frames[2].frame.extended);
  EXPECT_EQ(frames[2].line, 4U);
  EXPECT_TRUE(frames[3].frame.remote);
  EXPECT_TRUE(frames[4].frame.error);
  EXPECT_EQ(frames[4].frame.id, 0x40U);
  EXPECT_TRUE(frames[5].frame.fd);
  EXPECT_EQ(frames[5].line, 9U);
  EXPECT_EQ(frames[6].frame.id, 0x107U);
  EXPECT_EQ(frames[6].frame.data[7], 0xFF);
  EXPECT_EQ(frames[6].line, 13U);

  const CandumpReadCounts& c = reader.counts();
  EXPECT_EQ(c.lines, 13U);
  EXPECT_EQ(c.frames, 7U);
  EXPECT_EQ(c.comments, 1U);
  EXPECT_EQ(c.dropcount_lines, 2U);
  EXPECT_EQ(c.dropped_frames, 3U);
  EXPECT_EQ(c.blank, 1U);
  EXPECT_EQ(c.invalid, 2U);
  ASSERT_EQ(reader.problems().size(), 2U);
  EXPECT_EQ(reader.problems()[0].line_number, 10U);
  EXPECT_EQ(reader.problems()[0].reason, "timestamp needs 6 or 9 decimals");
  EXPECT_EQ(reader.problems()[1].line_number, 11U);
  EXPECT_EQ(reader.problems()[1].reason, "data is not hexadecimal");
  EXPECT_EQ(reader.problem_report(),
            "bench.log:10: timestamp needs 6 or 9 decimals: (1700000000.0007)  can0 101#00\n"
            "bench.log:11: data is not hexadecimal: (1700000000.000800)  can0 101#0A1B2C3D4E5F60Z1\n");
}

// A log the recorder was writing when the power went: the last line stops mid-frame. What
// parses of it would be a different, shorter frame, so it is reported and not replayed;
// every whole line before it is.
TEST(CandumpReader, ALastLineCutShortIsReportedNotReplayed) {
  const std::string whole =
      "(1700000000.000100) can0 101#0A1B2C3D4E5F6001\n"
      "(1700000000.000200) can0 102#40420F0000000002\n";
  // The last: ext4 can leave a cut file's tail as zeros (its size committed, its data not).
  for (const std::string& cut : {std::string("(1700000000.000300) can0 103#40420F"), std::string("(1700000000.0003"),
                                 std::string("("), std::string("\0\0\0", 3)}) {
    SCOPED_TRACE(cut);
    std::istringstream in(whole + cut);
    CandumpReader reader(in, "cut.log");
    const std::vector<Read> frames = read_all(reader);
    ASSERT_EQ(frames.size(), 2U);
    EXPECT_EQ(frames[1].frame.id, 0x102U);
    EXPECT_EQ(reader.counts().lines, 3U);
    EXPECT_EQ(reader.counts().invalid, 1U);
    ASSERT_EQ(reader.problems().size(), 1U);
    EXPECT_EQ(reader.problems()[0].line_number, 3U);
    EXPECT_NE(reader.problems()[0].reason.find("no newline: cut short"), std::string::npos);
    EXPECT_NE(reader.problem_report().find("cut.log:3: the last line has no newline"), std::string::npos);
  }
}

TEST(CandumpReader, KeepsOnlyTheFirstProblemsButCountsAll) {
  std::string log;
  for (int i = 0; i < 50; ++i) log += "junk\n(1700000000.000001) can0 101#01\n";
  std::istringstream in(log);
  CandumpReader reader(in, "junk.log", 5);
  EXPECT_EQ(read_all(reader).size(), 50U);
  EXPECT_EQ(reader.counts().invalid, 50U);
  ASSERT_EQ(reader.problems().size(), 5U);
  EXPECT_EQ(reader.problems()[4].line_number, 9U);
  EXPECT_NE(reader.problem_report().find("junk.log: 45 more invalid lines not listed"), std::string::npos);
}

TEST(CandumpReader, AnOverlongLineIsReportedAndReadingGoesOn) {
  std::string log = "(1700000000.000001) can0 101#01\n";
  log += "(1700000000.000002) can0 101#" + std::string(200000, 'A') + "\n";
  log += "(1700000000.000003) can0 102#02\n";
  log += std::string(CandumpReader::kMaxLineLength + 1, 'x') + "\n";
  log += "(1700000000.000004) can0 103#03\n";
  std::istringstream in(log);
  CandumpReader reader(in);
  const std::vector<Read> frames = read_all(reader);
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[1].frame.id, 0x102U);
  EXPECT_EQ(frames[1].line, 3U);
  EXPECT_EQ(frames[2].line, 5U);
  ASSERT_EQ(reader.problems().size(), 2U);
  EXPECT_EQ(reader.problems()[0].line_number, 2U);
  EXPECT_EQ(reader.problems()[0].reason, "line longer than 4096 characters");
  EXPECT_EQ(reader.problems()[1].line_number, 4U);
}

TEST(CandumpReader, EmptyInputAndCrlfLines) {
  std::istringstream empty("");
  CandumpReader none(empty);
  EXPECT_TRUE(read_all(none).empty());
  EXPECT_EQ(none.counts().lines, 0U);

  std::istringstream crlf("(1700000000.000001) can0 101#01\r\n(1700000000.000002) can0 101#02\r\n");
  CandumpReader reader(crlf);
  EXPECT_EQ(read_all(reader).size(), 2U);
  EXPECT_EQ(reader.counts().invalid, 0U);
}

TEST(CandumpReader, LinesAcrossTheReadBufferBoundary) {
  // Enough lines that many straddle the reader's 64 KiB buffer.
  std::ostringstream out;
  CandumpWriter writer(out);
  std::vector<CanFrame> written;
  for (int i = 0; i < 20000; ++i) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(0x100 + i % 7);
    f.length = static_cast<std::uint8_t>(i % 9);
    for (std::size_t b = 0; b < f.length; ++b) f.data[b] = static_cast<std::uint8_t>(i + static_cast<int>(b));
    writer.write(1'700'000'000'000'000'000 + std::int64_t{i} * 1000, i % 3 ? "can0" : "slcan0", f);
    written.push_back(f);
  }
  EXPECT_EQ(writer.frames_written(), 20000U);
  std::istringstream in(out.str());
  CandumpReader reader(in);
  const std::vector<Read> frames = read_all(reader);
  ASSERT_EQ(frames.size(), written.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].frame, written[i]) << i;
    ASSERT_EQ(frames[i].time_ns, 1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 1000);
    ASSERT_EQ(frames[i].interface, i % 3 ? "can0" : "slcan0");
  }
  EXPECT_EQ(reader.counts().invalid, 0U);
}

TEST(CandumpWriter, DropcountLineIsCandumpsOwn) {
  std::ostringstream out;
  CandumpWriter writer(out);
  writer.write_dropcount(1, "can0", 1);
  writer.write_dropcount(4, "can0", 5);
  EXPECT_EQ(out.str(),
            "DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 1)\n"
            "DROPCOUNT: dropped 4 CAN frames on 'can0' socket (total drops 5)\n");
  std::istringstream in(out.str());
  CandumpReader reader(in);
  EXPECT_TRUE(read_all(reader).empty());
  EXPECT_EQ(reader.counts().dropped_frames, 5U);
}

TEST(CandumpReader, FromAFileAndAMissingFile) {
  const std::string path = ::testing::TempDir() + "rimu_candump_reader_test.log";
  {
    std::ofstream f(path);
    f << "(1700000000.000001) can0 101#01\n";
  }
  CandumpReader reader(path);
  EXPECT_EQ(read_all(reader).size(), 1U);
  EXPECT_EQ(reader.name(), path);
  std::remove(path.c_str());
  try {
    CandumpReader missing("/nonexistent/dir/x.log");
    ADD_FAILURE() << "opened a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open candump log /nonexistent/dir/x.log: No such file or directory");
  }
  try {
    CandumpReader directory("/tmp");
    ADD_FAILURE() << "read a directory as a log";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open candump log /tmp: it is a directory");
  }
}

}  // namespace
}  // namespace rimu::replay
