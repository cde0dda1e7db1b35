#include "replay/log_replay.hpp"

#include <stdexcept>

namespace rimu::replay {

LogReplay::LogReplay(boost::asio::io_context& io, const std::string& log_path, std::vector<VirtualSource*> sources,
                     std::vector<std::vector<std::string>> source_aliases, ReplaySpeed speed)
    : name_(log_path),
      sources_(std::move(sources)),
      aliases_(std::move(source_aliases)),
      pacer_(io, speed, [this] { run_batch(); }),
      feed_(log_path, [this](std::string_view interface) { return source_for(interface); }) {
  if (sources_.empty()) throw std::invalid_argument("replay: no sources to replay into");
}

void LogReplay::start(std::function<void()> on_end) {
  on_end_ = std::move(on_end);
  running_ = true;
  // From the feed's thread, after run_batch found no batch ready: post is thread-safe.
  feed_.start([this] { pacer_.yield(); });
  pacer_.yield();
}

void LogReplay::stop() {
  running_ = false;
  pacer_.cancel();
  feed_.stop();
}

std::string LogReplay::problem_report() const {
  return CandumpReader::problem_report(name_, problems_, read_counts_.invalid);
}

const FeedRecord* LogReplay::next_record() {
  while (!batch_ || next_ == batch_->records.size()) {
    if (batch_) {
      if (batch_->last) return nullptr;
      feed_.recycle(std::move(batch_));
    }
    batch_ = feed_.take();
    next_ = 0;
    if (!batch_) return nullptr;  // the feed calls back when one is ready
    read_counts_ = batch_->counts;
    if (batch_->last) {
      problems_ = std::move(batch_->problems);
      read_error_ = std::move(batch_->read_error);
    }
  }
  return &batch_->records[next_];
}

int LogReplay::source_for(std::string_view interface) {
  if (last_source_ >= 0 && interface == last_interface_) return last_source_;
  int found = -1;
  if (sources_.size() == 1) {
    found = 0;
  } else {
    for (std::size_t i = 0; i < aliases_.size() && found < 0; ++i) {
      for (const std::string& a : aliases_[i]) {
        if (a == interface) {
          found = static_cast<int>(i);
          break;
        }
      }
    }
  }
  last_interface_.assign(interface);
  last_source_ = found;
  return found;
}

void LogReplay::run_batch() {
  if (!running_) return;
  for (std::size_t n = 0; n < kBatchFrames; ++n) {
    const FeedRecord* record = next_record();
    if (record == nullptr) {
      if (!batch_) return;  // waiting for the feed
      running_ = false;
      counts_.finished = true;
      if (on_end_) on_end_();
      return;
    }
    if (counts_.frames_injected == 0 && counts_.unmatched_interface == 0) counts_.first_time_ns = record->time_ns;
    if (!pacer_.due(record->time_ns)) return;
    ++next_;
    if (record->source < 0) {
      ++counts_.unmatched_interface;
      continue;
    }
    counts_.last_time_ns = record->time_ns;
    ++counts_.frames_injected;
    sources_[static_cast<std::size_t>(record->source)]->inject(record->frame, record->time_ns);
    if (!running_) return;  // the frame handler stopped the replay
  }
  pacer_.yield();
}

}  // namespace rimu::replay
