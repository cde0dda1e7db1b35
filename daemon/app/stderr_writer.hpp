#pragma once
// The daemon's log lines (std::cerr) written by a thread of their own. Under systemd stderr
// is a stream to journald, which blocks its writers when it falls behind (a busy journal, a
// slow disk under it); a line written from the io thread would then stall frame reception.
// While a StderrWriter lives, std::cerr goes into a bounded queue of whole lines instead,
// and its thread writes them to the descriptor. A line that finds the queue full is dropped
// and counted (STATS "log", and a line saying how many once the writer catches up), never
// waited for. The destructor puts std::cerr back and writes out what is queued (and a last
// line without its newline, waiting for room if it must).
//
// Thread use: std::cerr may be written from any thread (a mutex guards the line and the
// queue); appending a line is O(length), no allocation (both buffers reserved).

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <streambuf>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

namespace rimu::daemon {

class StderrWriter final : public std::streambuf {
 public:
  static constexpr std::size_t kDefaultQueueBytes = std::size_t{64} * 1024;

  explicit StderrWriter(int fd = 2, std::size_t queue_bytes = kDefaultQueueBytes);
  ~StderrWriter() override;
  StderrWriter(const StderrWriter&) = delete;
  StderrWriter& operator=(const StderrWriter&) = delete;

  std::uint64_t lines_queued() const;
  std::uint64_t lines_dropped() const;
  nlohmann::json stats_object() const;  // the "log" member of STATS

 protected:
  int_type overflow(int_type ch) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;

 private:
  void queue_line_locked();
  void run();

  int fd_;
  std::size_t queue_bytes_;
  std::streambuf* previous_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable room_;  // the queue was emptied (only the destructor waits)
  std::string line_;              // the line being written, up to its '\n'
  std::string queued_;            // whole lines, for the thread
  std::string writing_;           // the thread's, swapped with queued_
  bool stopping_ = false;
  std::uint64_t queued_lines_ = 0;
  std::uint64_t dropped_lines_ = 0;
  std::uint64_t dropped_reported_ = 0;
  std::uint64_t write_errors_ = 0;
  std::thread thread_;
};

}  // namespace rimu::daemon
