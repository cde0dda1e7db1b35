#include "replay/journal_replay.hpp"

#include <sys/stat.h>

#include <stdexcept>

#include "daemon/protocol/health_protocol.hpp"
#include "replay/iso_time.hpp"

namespace rimu::replay {

bool looks_like_journal(const std::string& path) {
  // Looking into a pipe would consume what it looks at: a FIFO or a character device
  // (/dev/stdin on a pipe) is read as a candump log, the stream rimu-sim -o - writes.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return false;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    return line[first] == '{';
  }
  return false;
}

JournalReplay::JournalReplay(boost::asio::io_context& io, const std::string& path, ReplaySpeed speed)
    : path_(path), in_(path), pacer_(io, speed, [this] { run_batch(); }) {
  if (!in_) throw std::runtime_error(path + ": cannot open");
}

void JournalReplay::start(std::function<void(const nlohmann::json&)> on_health, std::function<void()> on_end) {
  on_health_ = std::move(on_health);
  on_end_ = std::move(on_end);
  running_ = true;
  pacer_.yield();
}

void JournalReplay::stop() {
  running_ = false;
  pacer_.cancel();
}

void JournalReplay::note(const std::string& reason) {
  ++counts_.malformed;
  if (problems_.size() < kProblemsKept) problems_.push_back({counts_.lines, reason});
}

std::string JournalReplay::problem_report() const {
  std::string text;
  for (const JournalProblem& p : problems_)
    text += path_ + ":" + std::to_string(p.line_number) + ": " + p.reason + "\n";
  if (counts_.malformed > problems_.size()) {
    text += path_ + ": " + std::to_string(counts_.malformed - problems_.size()) + " more not shown\n";
  }
  return text;
}

void JournalReplay::run_batch() {
  if (!running_) return;
  std::string line;
  for (std::size_t n = 0; n < kBatchLines; ++n) {
    if (!have_pending_) {
      if (!std::getline(in_, line)) {
        running_ = false;
        if (on_end_) on_end_();
        return;
      }
      ++counts_.lines;
      if (line.find_first_not_of(" \t\r") == std::string::npos) {
        ++counts_.blank;
        continue;
      }
      if (line.size() > kMaxLineBytes) {
        note("line longer than " + std::to_string(kMaxLineBytes) + " bytes");
        continue;
      }
      nlohmann::json object = nlohmann::json::parse(line, nullptr, false);
      if (object.is_discarded() || !object.is_object()) {
        note("not a JSON object");
        continue;
      }
      if (object.value(protocol::kClassKey, "") != protocol::kClassHealth) {
        note("not a HEALTH object");
        continue;
      }
      const auto time = object.contains("time") && object["time"].is_string()
                            ? parse_iso_time(object["time"].get<std::string>())
                            : std::nullopt;
      if (!time) {
        note("HEALTH object without an ISO-8601 \"time\"");
        continue;
      }
      pending_ = std::move(object);
      pending_time_ns_ = *time;
      have_pending_ = true;
    }
    if (!pacer_.due(pending_time_ns_)) return;
    have_pending_ = false;
    ++counts_.health_objects;
    last_ = pending_;
    if (on_health_) on_health_(last_);
    if (!running_) return;
  }
  pacer_.yield();
}

}  // namespace rimu::replay
