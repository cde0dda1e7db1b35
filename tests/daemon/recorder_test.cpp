// The recorder's files: size rotation keeping N, whole lines per file, flush, reopen after a
// rename, a path that cannot be opened (counted, never fatal), and the frame log reading
// back through the candump reader with the frames that were recorded.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>

#include "daemon/recorder/recorder.hpp"
#include "daemon/recorder/rotating_file.hpp"
#include "replay/candump/candump_reader.hpp"
#include "rimud_process.hpp"

namespace rimu::daemon {
namespace {

class RecorderFiles : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::make_temp_dir("rimud-recorder"); }
  void TearDown() override { (void)std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  static bool exists(const std::string& p) { return ::access(p.c_str(), F_OK) == 0; }
  std::string dir_;
};

TEST_F(RecorderFiles, NothingReachesTheFileBeforeAFlush) {
  RotatingFile f(path("a.log"), 0, 1);
  f.append("one line\n");
  EXPECT_EQ(test::read_file(path("a.log")), "");
  f.flush();
  EXPECT_EQ(test::read_file(path("a.log")), "one line\n");
  EXPECT_EQ(f.stats().bytes_written, 9U);
}

TEST_F(RecorderFiles, RotatesBySizeKeepingN) {
  const std::string line(99, 'x');
  {
    RotatingFile f(path("r.log"), 1000, 3);
    for (int i = 0; i < 95; ++i) f.append(line + "\n");  // 9500 bytes: ten files' worth
    EXPECT_EQ(f.stats().rotations, 9U);
  }
  for (const char* name : {"r.log", "r.log.1", "r.log.2", "r.log.3"}) {
    const std::string text = test::read_file(path(name));
    SCOPED_TRACE(name);
    EXPECT_LE(text.size(), 1000U);
    EXPECT_EQ(text.size() % 100, 0U) << "a line was split across files";
  }
  EXPECT_FALSE(exists(path("r.log.4")));
  EXPECT_EQ(test::read_file(path("r.log.1")).size(), 1000U);
  EXPECT_EQ(test::read_file(path("r.log")).size(), 500U);  // the 5 lines after the 9th rotation
}

TEST_F(RecorderFiles, ReopenStartsANewFileAfterARename) {
  RotatingFile f(path("j.log"), 0, 1);
  f.append("before\n");
  f.flush();
  ASSERT_EQ(std::rename(path("j.log").c_str(), path("j.log.old").c_str()), 0);
  f.append("still old\n");  // buffered: goes to the renamed file, as with any open fd
  f.reopen();
  f.append("after\n");
  f.flush();
  EXPECT_EQ(test::read_file(path("j.log.old")), "before\nstill old\n");
  EXPECT_EQ(test::read_file(path("j.log")), "after\n");
  EXPECT_EQ(f.stats().reopens, 1U);
}

TEST_F(RecorderFiles, AnUnopenablePathIsCountedNotFatal) {
  RotatingFile f(path("missing-dir/x.log"), 0, 1);
  EXPECT_FALSE(f.is_open());
  EXPECT_NE(f.stats().last_error.find("missing-dir/x.log: cannot open"), std::string::npos) << f.stats().last_error;
  f.append("lost\n");
  f.flush();
  EXPECT_EQ(f.stats().bytes_dropped, 5U);
  // The directory appears (an admin fixes it): the next flush opens the file.
  ASSERT_EQ(::mkdir(path("missing-dir").c_str(), 0700), 0);
  f.append("kept\n");
  f.flush();
  EXPECT_TRUE(f.is_open());
  EXPECT_EQ(test::read_file(path("missing-dir/x.log")), "kept\n");
  EXPECT_TRUE(f.stats().last_error.empty());
}

TEST_F(RecorderFiles, FrameLogReadsBackAsCandump) {
  RecorderConfig c;
  c.enabled = true;
  c.frames_path = path("frames.log");
  c.journal_path = path("health.jsonl");
  {
    Recorder r(c, {"can0", "ttyUSB0"});
    drivers::CanFrame f;
    f.id = 0x101;
    f.length = 8;
    for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
    r.record_frame(drivers::ReceivedFrame{f, 1'700'000'000'123'456'000, 0});
    drivers::CanFrame e;
    e.id = 0x40;
    e.error = true;
    e.length = 8;
    r.record_frame(drivers::ReceivedFrame{e, 1'700'000'001'000'000'000, 1});
    r.record_health(nlohmann::json{{"class", "HEALTH"}, {"epoch", 1}});
    EXPECT_EQ(r.frames_recorded(), 2U);
    r.flush();
    EXPECT_EQ(r.stats_object()["frames_file"]["bytes_written"].get<std::size_t>(),
              test::read_file(path("frames.log")).size());
  }
  const std::string text = test::read_file(path("frames.log"));
  EXPECT_EQ(text.substr(0, text.find('\n')), "(1700000000.123456) can0 101#1011121314151617");
  replay::CandumpReader reader(path("frames.log"));
  replay::CandumpRecord rec;
  ASSERT_TRUE(reader.next(rec));
  EXPECT_EQ(rec.frame.id, 0x101U);
  EXPECT_EQ(rec.interface, "can0");
  ASSERT_TRUE(reader.next(rec));
  EXPECT_TRUE(rec.frame.error);
  EXPECT_EQ(rec.interface, "ttyUSB0");
  EXPECT_FALSE(reader.next(rec));
  EXPECT_EQ(reader.counts().invalid, 0U);
  EXPECT_EQ(test::read_file(path("health.jsonl")), "{\"class\":\"HEALTH\",\"epoch\":1}\n");
}

}  // namespace
}  // namespace rimu::daemon
