#pragma once
// `rimud --replay LOG`: a candump log fed through the virtual backend, so the frames take the
// live daemon's path (VirtualSource -> its frame handler -> the pipeline) with the log's
// receive timestamps as their host times. Paced at --speed (1 = as recorded, N = N times
// faster, max = as fast as the pipeline goes), in the io_context, in batches, so that a
// socket served at the same time stays responsive. The log is read on a thread of its own
// (LogFeed): a pipe that is slow to fill never holds the io_context. Constant memory
// whatever the log length.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/transport/asio.hpp"
#include "replay/virtual_source.hpp"
#include "replay/candump/candump_reader.hpp"
#include "replay/log_feed.hpp"
#include "replay/playback_pacer.hpp"

namespace rimu::replay {

struct LogReplayCounts {
  std::uint64_t frames_injected = 0;
  std::uint64_t unmatched_interface = 0;  // frames on an interface no source is named after
  std::int64_t first_time_ns = 0;
  std::int64_t last_time_ns = 0;
  bool finished = false;
};

class LogReplay {
 public:
  // Frames per io_context handler before yielding: large enough that the hop costs nothing
  // per frame, small enough that a client request waits microseconds, not a whole log.
  static constexpr std::size_t kBatchFrames = 4096;

  // sources[i] is the virtual source of the configured source i; source_aliases[i] are the
  // log interface names that go to it (its name, its interface). With one source, frames of
  // any interface go to it. Throws std::runtime_error when the log cannot be opened.
  LogReplay(boost::asio::io_context& io, const std::string& log_path, std::vector<VirtualSource*> sources,
            std::vector<std::vector<std::string>> source_aliases, ReplaySpeed speed);

  // Starts reading; on_end is called (in the io_context) after the last frame.
  void start(std::function<void()> on_end);
  void stop();

  // What the reader has read so far, in the io_context's thread: lines up to the batch being
  // replayed; at the end, the whole log's.
  const CandumpReadCounts& read_counts() const { return read_counts_; }
  // At the end: the first invalid lines (read_counts().invalid has them all), and why reading
  // stopped before the end of the input (a read error), empty when it did not.
  const std::vector<CandumpProblem>& problems() const { return problems_; }
  std::string problem_report() const;
  const std::string& read_error() const { return read_error_; }
  const LogReplayCounts& counts() const { return counts_; }

 private:
  void run_batch();
  const FeedRecord* next_record();
  int source_for(std::string_view interface);

  std::string name_;
  std::vector<VirtualSource*> sources_;
  std::vector<std::vector<std::string>> aliases_;
  PlaybackPacer pacer_;
  std::function<void()> on_end_;
  LogReplayCounts counts_;
  bool running_ = false;
  CandumpReadCounts read_counts_;
  std::vector<CandumpProblem> problems_;
  std::string read_error_;
  std::unique_ptr<FeedBatch> batch_;
  std::size_t next_ = 0;  // batch_->records[next_] is the next to replay
  // The feed's thread's (source_for):
  std::string last_interface_;
  int last_source_ = -1;
  LogFeed feed_;  // last: its thread stops before the members it uses go
};

}  // namespace rimu::replay
