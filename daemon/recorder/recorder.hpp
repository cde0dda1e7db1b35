#pragma once
// The optional recorder: every received frame to a candump log (as `candump -l` writes it,
// so `rimud --replay`, canplayer and log2asc read it back), and every health change to a
// JSON Lines journal (the lines `rimud --replay` prints). Both rotate by size.
//
// The calls here never wait on the disk: lines are formatted into a batch in memory and
// handed to the recorder's writer thread (recorder_writer.hpp), which writes, rotates and
// syncs. The daemon calls flush() from a timer every flush interval (at most a second):
// each tick hands the batch over and has both files written and fdatasync'ed, so a crash
// or a power cut loses at most the last interval (plus the sync's own time). reopen() on
// SIGHUP. When the disk falls a whole pool of batches behind, lines are dropped, counted
// (STATS: recorder.frames_dropped, health_lines_dropped) and reported (overflow_report()).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/config/daemon_config.hpp"
#include "daemon/recorder/recorder_writer.hpp"
#include "drivers/can_frame.hpp"

namespace rimu::daemon {

class Recorder {
 public:
  // source_names[i] names the interface column of frames from source i. batches and
  // batch_bytes size the writer's pool (tests make it small).
  Recorder(const RecorderConfig& config, std::vector<std::string> source_names,
           std::size_t batches = RecorderWriter::kDefaultBatches,
           std::size_t batch_bytes = RecorderWriter::kDefaultBatchBytes);

  // O(1), no allocation, never blocks on the disk (takes the writer's lock once a batch).
  void record_frame(const drivers::ReceivedFrame& frame);
  void record_health(const nlohmann::json& health_object);
  void flush();   // hand over; the writer writes and fdatasyncs both files. Never waits.
  void reopen();  // hand over; the writer reopens both files after it. Never waits.
  void drain();   // waits until everything recorded so far is written and synced

  std::uint64_t frames_recorded() const { return frames_; }
  std::uint64_t frames_dropped() const { return frames_dropped_; }
  std::uint64_t health_lines_recorded() const { return health_lines_; }
  std::uint64_t health_lines_dropped() const { return health_lines_dropped_; }
  // A line for the daemon's log when lines were dropped since the last call; else empty.
  std::optional<std::string> overflow_report();
  bool records_frames() const { return records_frames_; }
  bool records_health() const { return records_health_; }
  RecorderWriterSnapshot files() const { return writer_->snapshot(); }
  nlohmann::json stats_object() const;  // the "recorder" member of STATS

 private:
  std::vector<std::string> source_names_;
  std::size_t max_frame_line_;  // the longest candump line a frame of ours can make
  bool records_frames_;
  bool records_health_;
  std::unique_ptr<RecorderWriter> writer_;
  std::string line_;
  std::uint64_t frames_ = 0;
  std::uint64_t frames_dropped_ = 0;
  std::uint64_t health_lines_ = 0;
  std::uint64_t health_lines_dropped_ = 0;
  std::uint64_t frames_dropped_reported_ = 0;
  std::uint64_t health_lines_dropped_reported_ = 0;
};

}  // namespace rimu::daemon
