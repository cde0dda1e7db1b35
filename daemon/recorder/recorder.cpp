#include "daemon/recorder/recorder.hpp"

#include "replay/candump/candump_line.hpp"

namespace rimu::daemon {
namespace {

nlohmann::json file_stats(const RotatingFile* f) {
  if (f == nullptr) return nullptr;
  const RotatingFileStats& s = f->stats();
  return nlohmann::json{{"path", f->path()},
                        {"open", f->is_open()},
                        {"size", f->current_size()},
                        {"bytes_written", s.bytes_written},
                        {"bytes_dropped", s.bytes_dropped},
                        {"rotations", s.rotations},
                        {"reopens", s.reopens},
                        {"write_errors", s.write_errors},
                        {"error", s.last_error}};
}

}  // namespace

Recorder::Recorder(const RecorderConfig& config, std::vector<std::string> source_names)
    : source_names_(std::move(source_names)) {
  if (!config.frames_path.empty()) {
    frames_file_ = std::make_unique<RotatingFile>(config.frames_path, config.frames_max_bytes, config.frames_keep);
  }
  if (!config.journal_path.empty()) {
    journal_file_ = std::make_unique<RotatingFile>(config.journal_path, config.frames_max_bytes, config.frames_keep);
  }
}

void Recorder::record_frame(const drivers::ReceivedFrame& frame) {
  if (!frames_file_) return;
  static const std::string kUnknown = "unknown";
  const std::string& name = frame.source < source_names_.size() ? source_names_[frame.source] : kUnknown;
  line_.clear();
  replay::append_candump_line(line_, frame.host_time_ns, name, frame.frame);
  frames_file_->append(line_);
  ++frames_;
}

void Recorder::record_health(const nlohmann::json& health_object) {
  if (!journal_file_) return;
  line_ = health_object.dump();
  line_ += '\n';
  journal_file_->append(line_);
  ++health_lines_;
}

void Recorder::flush() {
  if (frames_file_) frames_file_->flush();
  if (journal_file_) journal_file_->flush();
}

void Recorder::reopen() {
  if (frames_file_) frames_file_->reopen();
  if (journal_file_) journal_file_->reopen();
}

nlohmann::json Recorder::stats_object() const {
  return nlohmann::json{{"frames", frames_},
                        {"health_lines", health_lines_},
                        {"frames_file", file_stats(frames_file_.get())},
                        {"journal_file", file_stats(journal_file_.get())}};
}

}  // namespace rimu::daemon
