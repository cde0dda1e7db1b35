#pragma once
// `rimud --replay LOG`: a candump log fed through the virtual backend, so the frames take the
// live daemon's path (VirtualSource -> its frame handler -> the pipeline) with the log's
// receive timestamps as their host times. Paced at --speed (1 = as recorded, N = N times
// faster, max = as fast as the pipeline goes), in the io_context, in batches, so that a
// socket served at the same time stays responsive. Constant memory whatever the log length.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/transport/asio.hpp"
#include "replay/virtual_source.hpp"
#include "replay/candump/candump_reader.hpp"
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

  const replay::CandumpReader& reader() const { return reader_; }
  const LogReplayCounts& counts() const { return counts_; }

 private:
  void run_batch();
  int source_for(std::string_view interface);

  replay::CandumpReader reader_;
  std::vector<VirtualSource*> sources_;
  std::vector<std::vector<std::string>> aliases_;
  PlaybackPacer pacer_;
  std::function<void()> on_end_;
  LogReplayCounts counts_;
  bool running_ = false;
  bool have_pending_ = false;
  replay::CandumpRecord pending_;
  std::string last_interface_;
  int last_source_ = -1;
};

}  // namespace rimu::replay
