// The recorder under a full disk (docs/robustness.md, "a full disk under the recorder"):
// /dev/full gives every write ENOSPC, as a full filesystem does; RLIMIT_FSIZE gives a file
// that fills up part-way and then has room again, which /dev/full cannot. Writes that fail
// are dropped and counted, the error is kept for STATS, nothing throws, and once there is
// room the log goes on and stays readable.

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/recorder/recorder.hpp"
#include "daemon/recorder/rotating_file.hpp"
#include "drivers/can_frame.hpp"
#include "replay/candump/candump_reader.hpp"

namespace rimu::daemon {
namespace {

drivers::ReceivedFrame frame(int i) {
  drivers::ReceivedFrame r;
  r.frame.id = 0x101 + static_cast<std::uint32_t>(i % 7);
  r.frame.length = 8;
  for (std::size_t b = 0; b < 8; ++b) r.frame.data[b] = static_cast<std::uint8_t>(i + static_cast<int>(b));
  r.host_time_ns = 1'700'000'000'000'000'000 + std::int64_t{i} * 1'428'000;  // whole us, as candump writes
  return r;
}

RecorderConfig frames_to(const std::string& path) {
  RecorderConfig c;
  c.enabled = true;
  c.frames_path = path;
  c.journal_path = "";
  c.frames_max_bytes = 0;  // never rotate: rotating would rename the device node
  return c;
}

TEST(FullDisk, EveryWriteFailingIsDroppedCountedAndReportedNeverThrown) {
  Recorder recorder(frames_to("/dev/full"), {"can0"});
  ASSERT_TRUE(recorder.records_frames());
  for (int i = 0; i < 2000; ++i) recorder.record_frame(frame(i));
  EXPECT_NO_THROW(recorder.drain());
  const RotatingFileStats s = recorder.files().frames.stats;
  EXPECT_EQ(s.bytes_written, 0U);
  EXPECT_GT(s.bytes_dropped, 2000U * 40U);  // every line (~47 bytes) lost, and counted
  EXPECT_GE(s.write_errors, 1U);
  EXPECT_NE(s.last_error.find("/dev/full"), std::string::npos) << s.last_error;
  EXPECT_NE(s.last_error.find("No space left on device"), std::string::npos) << s.last_error;
  EXPECT_EQ(recorder.frames_recorded(), 2000U);

  // It keeps trying (a fresh open at every flush) and keeps failing the same way.
  const std::uint64_t errors = s.write_errors;
  for (int i = 0; i < 100; ++i) recorder.record_frame(frame(i));
  EXPECT_NO_THROW(recorder.drain());
  EXPECT_GT(recorder.files().frames.stats.write_errors, errors);

  // STATS carries it.
  const nlohmann::json stats = recorder.stats_object();
  EXPECT_EQ(stats["frames_file"]["bytes_written"], 0);
  EXPECT_NE(stats["frames_file"]["error"].get<std::string>().find("No space left"), std::string::npos);
}

// Sets RLIMIT_FSIZE for the test's duration; SIGXFSZ ignored, so writes past it fail (EFBIG)
// instead of killing the process.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = saved_;
    limited.rlim_cur = bytes;
    ok_ = setrlimit(RLIMIT_FSIZE, &limited) == 0;
  }
  ~FileSizeLimit() { lift(); }
  void lift() {
    if (lifted_) return;
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_handler_);
    lifted_ = true;
  }
  bool ok() const { return ok_; }

 private:
  rlimit saved_{};
  void (*previous_handler_)(int) = SIG_DFL;
  bool ok_ = false;
  bool lifted_ = false;
};

TEST(FullDisk, AFileThatFillsUpAndHasRoomAgainGoesOnAndStaysReadable) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rimud-full-disk-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "frames.log").string();
  constexpr rlim_t kRoom = 8192;
  {
    Recorder recorder(frames_to(path), {"can0"});
    {
      FileSizeLimit limit(kRoom);
      ASSERT_TRUE(limit.ok());
      for (int i = 0; i < 3000; ++i) {
        recorder.record_frame(frame(i));
        if (i % 100 == 99) recorder.drain();  // the daemon's one-second timer, waited for
      }
      const RotatingFileStats s = recorder.files().frames.stats;
      EXPECT_EQ(s.bytes_written, kRoom);
      EXPECT_GT(s.bytes_dropped, 0U);
      EXPECT_GE(s.write_errors, 1U);
      EXPECT_NE(s.last_error.find("File too large"), std::string::npos) << s.last_error;
    }
    // Room again: the next flush reopens and the frames recorded from now on are written.
    for (int i = 3000; i < 3200; ++i) recorder.record_frame(frame(i));
    recorder.drain();
    const RotatingFileStats s = recorder.files().frames.stats;
    EXPECT_GT(s.bytes_written, kRoom);
    EXPECT_TRUE(s.last_error.empty()) << s.last_error;
  }

  // The log reads back: the frames before the disk filled, at most one line cut where it
  // filled (joined with the first line written after), and everything after.
  replay::CandumpReader reader(path);
  std::vector<std::int64_t> times;
  replay::CandumpRecord r;
  while (reader.next(r)) times.push_back(r.time_ns);
  EXPECT_LE(reader.counts().invalid, 1U) << reader.problem_report();
  ASSERT_GE(times.size(), 199U + kRoom / 60);
  // The last 199 frames are the ones recorded after the disk had room, in order.
  for (int i = 0; i < 199; ++i) {
    EXPECT_EQ(times[times.size() - 199 + static_cast<std::size_t>(i)], frame(3001 + i).host_time_ns) << i;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rimu::daemon
