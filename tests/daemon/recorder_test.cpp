// The recorder's files: size rotation keeping N, whole lines per file, flush, reopen after a
// rename, a path that cannot be opened (counted, never fatal), and the frame log reading
// back through the candump reader with the frames that were recorded. And its writer
// thread: order kept, rotation and reopen across it, everything drained when it stops, and
// a disk that does not keep up (a FIFO nobody reads: the kernel blocks the writer as a
// stalled disk would) costing dropped lines that are counted, never a wait.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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
    r.drain();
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

// Frame i carries i in its first four data bytes, so order, loss and duplication show.
drivers::ReceivedFrame numbered_frame(std::uint32_t i) {
  drivers::CanFrame f;
  f.id = 0x101;
  f.length = 4;
  for (int b = 0; b < 4; ++b) f.data[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(i >> (8 * (3 - b)));
  return drivers::ReceivedFrame{f, 1'700'000'000'000'000'000 + std::int64_t{i} * 1'000'000, 0};
}

std::vector<std::uint32_t> numbers_in(const std::string& candump_text, std::uint64_t* invalid = nullptr) {
  std::istringstream in(candump_text);
  replay::CandumpReader reader(in);
  replay::CandumpRecord rec;
  std::vector<std::uint32_t> out;
  while (reader.next(rec)) {
    std::uint32_t n = 0;
    for (int b = 0; b < 4; ++b) n = (n << 8) | rec.frame.data[static_cast<std::size_t>(b)];
    out.push_back(n);
  }
  if (invalid != nullptr) *invalid = reader.counts().invalid;
  return out;
}

RecorderConfig frames_only(const std::string& path, std::uint64_t max_bytes = 0, int keep = 1) {
  RecorderConfig c;
  c.enabled = true;
  c.frames_path = path;
  c.journal_path = "";
  c.frames_max_bytes = max_bytes;
  c.frames_keep = keep;
  return c;
}

TEST_F(RecorderFiles, TheWriterKeepsTheOrderAndDrainsWhenItStops) {
  constexpr std::uint32_t kFrames = 20000;  // ~700 KB: many 4 KiB batches, all fit the pool
  {
    Recorder r(frames_only(path("f.log")), {"can0"}, 256, 4096);
    for (std::uint32_t i = 0; i < kFrames; ++i) {
      r.record_frame(numbered_frame(i));
      if (i % 1000 == 999) r.flush();
    }
    ASSERT_EQ(r.frames_dropped(), 0U);
    EXPECT_EQ(r.frames_recorded(), kFrames);
    // No flush after the last frames: the destructor must write them out.
  }
  const std::vector<std::uint32_t> got = numbers_in(test::read_file(path("f.log")));
  ASSERT_EQ(got.size(), kFrames);
  for (std::uint32_t i = 0; i < kFrames; ++i) ASSERT_EQ(got[i], i) << "at frame " << i;
}

TEST_F(RecorderFiles, FlushSyncsAndDrainWaitsForIt) {
  Recorder r(frames_only(path("s.log")), {"can0"});
  for (std::uint32_t i = 0; i < 100; ++i) r.record_frame(numbered_frame(i));
  r.drain();
  const RecorderWriterSnapshot s = r.files();
  EXPECT_GE(s.frames.stats.syncs, 1U);
  EXPECT_EQ(s.frames.stats.sync_errors, 0U);
  EXPECT_GE(s.syncs, 1U);
  EXPECT_EQ(s.queued, 0U);
  EXPECT_EQ(numbers_in(test::read_file(path("s.log"))).size(), 100U);
  EXPECT_EQ(r.stats_object()["frames_file"]["syncs"], s.frames.stats.syncs);
}

TEST_F(RecorderFiles, RotationAcrossTheWriterLosesAndDuplicatesNothing) {
  constexpr std::uint32_t kFrames = 5000;
  constexpr std::uint64_t kMax = 16 * 1024;
  constexpr int kKeep = 20;  // enough to keep every file of the run
  {
    Recorder r(frames_only(path("r.log"), kMax, kKeep), {"can0"}, 64, 4096);  // fits: no drop
    for (std::uint32_t i = 0; i < kFrames; ++i) {
      r.record_frame(numbered_frame(i));
      if (i % 500 == 499) r.flush();
    }
    r.drain();
    ASSERT_EQ(r.frames_dropped(), 0U);
    EXPECT_GE(r.files().frames.stats.rotations, 5U);
  }
  std::string all;
  for (int k = kKeep; k >= 1; --k) {
    const std::string p = path("r.log." + std::to_string(k));
    if (!exists(p)) continue;
    const std::string text = test::read_file(p);
    EXPECT_LE(text.size(), kMax) << p;
    EXPECT_EQ(text.back(), '\n') << p << " ends inside a line";
    all += text;
  }
  all += test::read_file(path("r.log"));
  std::uint64_t invalid = 1;
  const std::vector<std::uint32_t> got = numbers_in(all, &invalid);
  EXPECT_EQ(invalid, 0U);
  ASSERT_EQ(got.size(), kFrames);
  for (std::uint32_t i = 0; i < kFrames; ++i) ASSERT_EQ(got[i], i) << "at frame " << i;
}

TEST_F(RecorderFiles, ReopenAcrossTheWriterSplitsWhereItWasAsked) {
  Recorder r(frames_only(path("o.log")), {"can0"});
  for (std::uint32_t i = 0; i < 300; ++i) r.record_frame(numbered_frame(i));
  r.drain();
  ASSERT_EQ(std::rename(path("o.log").c_str(), path("o.log.old").c_str()), 0);
  for (std::uint32_t i = 300; i < 600; ++i) r.record_frame(numbered_frame(i));
  r.reopen();  // logrotate's SIGHUP: what came before it still goes to the moved file
  for (std::uint32_t i = 600; i < 900; ++i) r.record_frame(numbered_frame(i));
  r.drain();
  const std::vector<std::uint32_t> old_file = numbers_in(test::read_file(path("o.log.old")));
  const std::vector<std::uint32_t> new_file = numbers_in(test::read_file(path("o.log")));
  ASSERT_EQ(old_file.size(), 600U);
  ASSERT_EQ(new_file.size(), 300U);
  EXPECT_EQ(old_file.back(), 599U);
  EXPECT_EQ(new_file.front(), 600U);
  EXPECT_EQ(r.files().frames.stats.reopens, 1U);
}

TEST_F(RecorderFiles, AStalledDiskCostsCountedDropsNeverAWait) {
  // A FIFO stands for the stalled disk: once its 64 KiB pipe buffer is full, the writer
  // thread's write(2) blocks until the test reads, as it would on a disk that stopped.
  const std::string fifo = path("stalled.log");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(reader, 0);
  constexpr std::uint32_t kFrames = 50000;  // ~2 MB: far more than the pipe and the pool
  std::string received;
  std::thread drainer;
  std::uint64_t recorded = 0;
  {
    Recorder r(frames_only(fifo), {"can0"}, 4, 4096);
    const auto start = std::chrono::steady_clock::now();
    for (std::uint32_t i = 0; i < kFrames; ++i) {
      r.record_frame(numbered_frame(i));
      if (i % 1000 == 999) r.flush();
    }
    const auto took = std::chrono::steady_clock::now() - start;
    // Not a timing test: the writer is blocked for as long as the test likes; a recorder
    // that waited for it would never get here. The bound is only for a useful message.
    EXPECT_LT(took, std::chrono::seconds(30));
    EXPECT_GT(r.frames_dropped(), 0U);
    EXPECT_EQ(r.frames_recorded() + r.frames_dropped(), kFrames);
    const std::optional<std::string> report = r.overflow_report();
    ASSERT_TRUE(report.has_value());
    EXPECT_NE(report->find(std::to_string(r.frames_dropped()) + " frames"), std::string::npos) << *report;
    EXPECT_FALSE(r.overflow_report().has_value()) << "the same drops reported twice";
    const nlohmann::json stats = r.stats_object();
    EXPECT_EQ(stats["frames_dropped"], r.frames_dropped());
    EXPECT_EQ(stats["queue"]["queued_high_water"], 3U);  // the pool of 4 minus the one being filled
    // The disk comes back: everything queued is written, in order, and nothing twice.
    const int flags = ::fcntl(reader, F_GETFL);
    ASSERT_EQ(::fcntl(reader, F_SETFL, flags & ~O_NONBLOCK), 0);
    drainer = std::thread([&] {
      char buf[65536];
      for (;;) {
        const ssize_t n = ::read(reader, buf, sizeof buf);
        if (n <= 0) return;
        received.append(buf, static_cast<std::size_t>(n));
      }
    });
    r.drain();
    recorded = r.frames_recorded();
  }  // the recorder closes the FIFO's only writer: the drainer reads its end
  drainer.join();
  ::close(reader);
  const std::vector<std::uint32_t> got = numbers_in(received);
  EXPECT_EQ(got.size(), recorded);
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
  EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "a frame written twice";
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.front(), 0U);
}

}  // namespace
}  // namespace rimu::daemon
