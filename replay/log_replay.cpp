#include "replay/log_replay.hpp"

#include <stdexcept>

namespace rimu::replay {

LogReplay::LogReplay(boost::asio::io_context& io, const std::string& log_path, std::vector<VirtualSource*> sources,
                     std::vector<std::vector<std::string>> source_aliases, ReplaySpeed speed)
    : reader_(log_path),
      sources_(std::move(sources)),
      aliases_(std::move(source_aliases)),
      pacer_(io, speed, [this] { run_batch(); }) {
  if (sources_.empty()) throw std::invalid_argument("replay: no sources to replay into");
}

void LogReplay::start(std::function<void()> on_end) {
  on_end_ = std::move(on_end);
  running_ = true;
  pacer_.yield();
}

void LogReplay::stop() {
  running_ = false;
  pacer_.cancel();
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
    if (!have_pending_) {
      if (!reader_.next(pending_)) {
        running_ = false;
        counts_.finished = true;
        if (on_end_) on_end_();
        return;
      }
      have_pending_ = true;
      if (counts_.frames_injected == 0 && counts_.unmatched_interface == 0) {
        counts_.first_time_ns = pending_.time_ns;
      }
    }
    if (!pacer_.due(pending_.time_ns)) return;
    have_pending_ = false;
    const int source = source_for(pending_.interface);
    if (source < 0) {
      ++counts_.unmatched_interface;
      continue;
    }
    counts_.last_time_ns = pending_.time_ns;
    ++counts_.frames_injected;
    sources_[static_cast<std::size_t>(source)]->inject(pending_.frame, pending_.time_ns);
    if (!running_) return;  // the frame handler stopped the replay
  }
  pacer_.yield();
}

}  // namespace rimu::replay
