#pragma once
// The reading half of `rimud --replay LOG`: the candump log read and parsed on a thread of
// its own into a bounded queue of batches, which the replay takes in its io_context. A log
// that comes through a pipe or a FIFO (rimu-sim -o - into rimud) can leave its reader waiting
// for any length of time, and that wait happens here, never on the loop that serves the
// health socket; parsing runs beside the pipeline, on another core; and a pipe is read as
// it fills (whatever it holds, in its largest size), not in whole buffers, so neither end
// waits for the other one page at a time. Constant memory: kBatches batches of at most
// kBatchRecords frames.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "replay/candump/candump_reader.hpp"

namespace rimu::replay {

struct FeedRecord {
  std::int64_t time_ns = 0;
  int source = -1;  // from the feed's source_for; -1: no source is named after its interface
  CanFrame frame;
};

struct FeedBatch {
  std::vector<FeedRecord> records;
  CandumpReadCounts counts;  // the reader's, up to this batch's last line
  bool last = false;         // the input ended after it; then also:
  std::vector<CandumpProblem> problems;
  std::string read_error;  // why reading stopped early, empty at the end of the input
};

class LogFeed {
 public:
  static constexpr std::size_t kBatchRecords = 4096;
  static constexpr std::size_t kBatches = 4;

  // Opens the log (a file, a FIFO, a character device; a FIFO's writer may come later, and
  // is waited for on the feed's thread). Throws std::runtime_error naming it when it cannot
  // be opened or is a directory. source_for maps a frame's interface to a source index or
  // -1; it is called on the feed's thread.
  LogFeed(const std::string& path, std::function<int(std::string_view)> source_for);
  ~LogFeed();
  LogFeed(const LogFeed&) = delete;
  LogFeed& operator=(const LogFeed&) = delete;

  // Starts reading. ready is called, on the feed's thread, when a batch comes after take()
  // found none: the consumer's cue to take again.
  void start(std::function<void()> ready);
  // The next batch in input order, or null when none is ready yet (ready follows). Hand it
  // back with recycle() once read.
  std::unique_ptr<FeedBatch> take();
  void recycle(std::unique_ptr<FeedBatch> batch);
  // Ends the thread, wherever it waits (for input, a writer, a free batch); idempotent.
  void stop();

 private:
  void run();
  std::size_t read_some(char* buffer, std::size_t capacity);
  bool wait_readable();
  bool acquire();
  void publish();

  std::string path_;
  std::function<int(std::string_view)> source_for_;
  std::function<void()> ready_;
  int fd_ = -1;
  int wake_fd_ = -1;              // an eventfd that stop() signals, to end a wait in poll()
  bool awaiting_writer_ = false;  // a FIFO not yet read from
  std::thread thread_;

  // The feed's thread only.
  const CandumpReader* reader_ = nullptr;
  std::unique_ptr<FeedBatch> filling_;
  std::string read_error_;

  std::mutex mutex_;
  std::condition_variable freed_;
  std::deque<std::unique_ptr<FeedBatch>> free_;
  std::deque<std::unique_ptr<FeedBatch>> full_;
  bool consumer_waiting_ = false;
  std::atomic<bool> stopping_ = false;  // written under mutex_, for freed_
};

}  // namespace rimu::replay
