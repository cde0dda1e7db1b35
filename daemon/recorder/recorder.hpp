#pragma once
// The optional recorder: every received frame to a candump log (as `candump -l` writes it,
// so `rimud --replay`, canplayer and log2asc read it back), and every health change to a
// JSON Lines journal (the lines `rimud --replay` prints). Both rotate by size; the daemon
// calls flush() from a timer at least once a second, so a crash loses at most the last
// second; reopen() on SIGHUP.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/config/daemon_config.hpp"
#include "daemon/recorder/rotating_file.hpp"
#include "drivers/can_frame.hpp"

namespace rimu::daemon {

class Recorder {
 public:
  // source_names[i] names the interface column of frames from source i.
  Recorder(const RecorderConfig& config, std::vector<std::string> source_names);

  void record_frame(const drivers::ReceivedFrame& frame);
  void record_health(const nlohmann::json& health_object);
  void flush();
  void reopen();

  std::uint64_t frames_recorded() const { return frames_; }
  std::uint64_t health_lines_recorded() const { return health_lines_; }
  const RotatingFile* frames_file() const { return frames_file_.get(); }
  const RotatingFile* journal_file() const { return journal_file_.get(); }
  nlohmann::json stats_object() const;  // the "recorder" member of STATS

 private:
  std::vector<std::string> source_names_;
  std::unique_ptr<RotatingFile> frames_file_;
  std::unique_ptr<RotatingFile> journal_file_;
  std::string line_;
  std::uint64_t frames_ = 0;
  std::uint64_t health_lines_ = 0;
};

}  // namespace rimu::daemon
