#include "daemon/recorder/recorder.hpp"

#include <algorithm>

#include "replay/candump/candump_line.hpp"

namespace rimu::daemon {
namespace {

const std::string kUnknownSource = "unknown";

// "(1700000000.123456) " + name + " " + a CAN FD frame: "12345678##F" and 64 bytes in hex.
constexpr std::size_t kFrameTextBytes = 24 + 1 + 12 + 2 * 64 + 1;

nlohmann::json file_stats(const RecorderFileSnapshot& f) {
  if (!f.present) return nullptr;
  const RotatingFileStats& s = f.stats;
  return nlohmann::json{{"path", f.path},
                        {"open", f.open},
                        {"size", f.size},
                        {"bytes_written", s.bytes_written},
                        {"bytes_dropped", s.bytes_dropped},
                        {"rotations", s.rotations},
                        {"reopens", s.reopens},
                        {"write_errors", s.write_errors},
                        {"syncs", s.syncs},
                        {"sync_errors", s.sync_errors},
                        {"error", s.last_error}};
}

std::unique_ptr<RotatingFile> open_log(const std::string& path, const RecorderConfig& config) {
  if (path.empty()) return nullptr;
  return std::make_unique<RotatingFile>(path, config.frames_max_bytes, config.frames_keep);
}

}  // namespace

Recorder::Recorder(const RecorderConfig& config, std::vector<std::string> source_names, std::size_t batches,
                   std::size_t batch_bytes)
    : source_names_(std::move(source_names)),
      max_frame_line_(kFrameTextBytes + kUnknownSource.size()),
      records_frames_(!config.frames_path.empty()),
      records_health_(!config.journal_path.empty()) {
  for (const std::string& name : source_names_) {
    max_frame_line_ = std::max(max_frame_line_, kFrameTextBytes + name.size());
  }
  writer_ = std::make_unique<RecorderWriter>(open_log(config.frames_path, config),
                                             open_log(config.journal_path, config), batches, batch_bytes);
}

void Recorder::record_frame(const drivers::ReceivedFrame& frame) {
  if (!records_frames_) return;
  std::string* text = writer_->frame_room(max_frame_line_);
  if (text == nullptr) {
    ++frames_dropped_;
    return;
  }
  const std::string& name = frame.source < source_names_.size() ? source_names_[frame.source] : kUnknownSource;
  replay::append_candump_line(*text, frame.host_time_ns, name, frame.frame);
  ++frames_;
}

void Recorder::record_health(const nlohmann::json& health_object) {
  if (!records_health_) return;
  line_ = health_object.dump();
  line_ += '\n';
  std::string* text = writer_->journal_room(line_.size());
  if (text == nullptr) {
    ++health_lines_dropped_;
    return;
  }
  text->append(line_);
  ++health_lines_;
}

void Recorder::flush() {
  writer_->sync();
#ifdef RIMUD_TEST_RECORDER_WAITS_FOR_DISK
  // Only in rimud-recorder-waits, a test build (tests/system/daemon/CMakeLists.txt): the
  // caller, the io thread, waits for the writes and the fdatasync, as before issue 17, so that
  // system_power_cut shows its latency bound catches a loop that waits on the disk.
  writer_->drain();
#endif
}
void Recorder::reopen() { writer_->reopen(); }
void Recorder::drain() { writer_->drain(); }

std::optional<std::string> Recorder::overflow_report() {
  const std::uint64_t frames = frames_dropped_ - frames_dropped_reported_;
  const std::uint64_t lines = health_lines_dropped_ - health_lines_dropped_reported_;
  if (frames == 0 && lines == 0) return std::nullopt;
  frames_dropped_reported_ = frames_dropped_;
  health_lines_dropped_reported_ = health_lines_dropped_;
  const RecorderWriterSnapshot s = writer_->snapshot();
  return "recorder: the disk is not keeping up (all " + std::to_string(s.batches) + " batches queued, slowest sync " +
         std::to_string(s.sync_max_ns / 1'000'000) + " ms): " + std::to_string(frames) + " frames and " +
         std::to_string(lines) + " health lines dropped (" + std::to_string(frames_dropped_) + " and " +
         std::to_string(health_lines_dropped_) + " in all)";
}

nlohmann::json Recorder::stats_object() const {
  const RecorderWriterSnapshot s = writer_->snapshot();
  return nlohmann::json{{"frames", frames_},
                        {"frames_dropped", frames_dropped_},
                        {"health_lines", health_lines_},
                        {"health_lines_dropped", health_lines_dropped_},
                        {"queue",
                         {{"batches", s.batches},
                          {"queued", s.queued},
                          {"queued_high_water", s.queued_high_water},
                          {"batches_written", s.batches_written},
                          {"syncs", s.syncs},
                          {"sync_last_ms", static_cast<double>(s.sync_last_ns) / 1e6},
                          {"sync_max_ms", static_cast<double>(s.sync_max_ns) / 1e6}}},
                        {"frames_file", file_stats(s.frames)},
                        {"journal_file", file_stats(s.journal)}};
}

}  // namespace rimu::daemon
