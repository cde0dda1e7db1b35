#pragma once
// `rimud --replay JOURNAL`: a health journal the recorder wrote (JSON Lines, one HEALTH
// object per change) played back as it was recorded: each HEALTH object is handed on at its
// own "time", paced like a frame log, so socket clients see the recorded timeline again.
// Lines that are not HEALTH objects are counted and reported with their line number, never
// fatal.

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/transport/asio.hpp"
#include "replay/playback_pacer.hpp"

namespace rimu::replay {

struct JournalProblem {
  std::uint64_t line_number = 0;
  std::string reason;
};

struct JournalCounts {
  std::uint64_t lines = 0;
  std::uint64_t health_objects = 0;
  std::uint64_t blank = 0;
  std::uint64_t malformed = 0;
};

// True when the file looks like a journal rather than a candump log: its first line that is
// neither blank nor a '#' comment starts with '{'. Anything but a regular file (a FIFO, a
// pipe as /dev/stdin) is not opened and counts as a candump log.
bool looks_like_journal(const std::string& path);

class JournalReplay {
 public:
  static constexpr std::size_t kBatchLines = 1024;
  static constexpr std::size_t kProblemsKept = 100;
  static constexpr std::size_t kMaxLineBytes = 1 << 20;

  // Throws std::runtime_error naming the file when it cannot be opened.
  JournalReplay(boost::asio::io_context& io, const std::string& path, ReplaySpeed speed);

  void start(std::function<void(const nlohmann::json&)> on_health, std::function<void()> on_end);
  void stop();

  const JournalCounts& counts() const { return counts_; }
  const std::vector<JournalProblem>& problems() const { return problems_; }
  std::string problem_report() const;  // "journal.jsonl:12: not JSON: ...", one per line
  const nlohmann::json& last_health() const { return last_; }

 private:
  void run_batch();
  void note(const std::string& reason);

  std::string path_;
  std::ifstream in_;
  PlaybackPacer pacer_;
  std::function<void(const nlohmann::json&)> on_health_;
  std::function<void()> on_end_;
  JournalCounts counts_;
  std::vector<JournalProblem> problems_;
  nlohmann::json last_;
  nlohmann::json pending_;
  std::int64_t pending_time_ns_ = 0;
  bool have_pending_ = false;
  bool running_ = false;
};

}  // namespace rimu::replay
