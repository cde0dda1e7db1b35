#include "replay/log_replay.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace rimu::replay {

ReplaySpeed ReplaySpeed::parse(std::string_view text) {
  if (text == "max") return ReplaySpeed{true, 0.0};
  double factor = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, factor);
  if (ec != std::errc() || ptr != end || !std::isfinite(factor) || factor <= 0.0) {
    throw std::invalid_argument("--speed '" + std::string(text) + "': expected a positive number or 'max'");
  }
  return ReplaySpeed{false, factor};
}

LogReplay::LogReplay(boost::asio::io_context& io, const std::string& log_path,
                     std::vector<VirtualSource*> sources, std::vector<std::vector<std::string>> source_aliases,
                     ReplaySpeed speed)
    : io_(io),
      reader_(log_path),
      sources_(std::move(sources)),
      aliases_(std::move(source_aliases)),
      speed_(speed),
      timer_(io) {
  if (sources_.empty()) throw std::invalid_argument("replay: no sources to replay into");
}

void LogReplay::start(std::function<void()> on_end) {
  on_end_ = std::move(on_end);
  running_ = true;
  boost::asio::post(io_, [this] { run_batch(); });
}

void LogReplay::stop() {
  running_ = false;
  timer_.cancel();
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
        wall_start_ = std::chrono::steady_clock::now();
      }
    }
    if (!speed_.max) {
      const double log_elapsed_ns = static_cast<double>(pending_.time_ns - counts_.first_time_ns);
      const auto due = wall_start_ + std::chrono::nanoseconds(static_cast<std::int64_t>(log_elapsed_ns / speed_.factor));
      // Waking for every frame of a 7 kHz bus would cost more than the frames; a frame up to
      // a millisecond early is as good as on time for a replay.
      if (due > std::chrono::steady_clock::now() + std::chrono::milliseconds(1)) {
        timer_.expires_at(due);
        timer_.async_wait([this](const boost::system::error_code& ec) {
          if (!ec) run_batch();
        });
        return;
      }
    }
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
  boost::asio::post(io_, [this] { run_batch(); });
}

}  // namespace rimu::replay
