#include "replay/playback_pacer.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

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

PlaybackPacer::PlaybackPacer(boost::asio::io_context& io, ReplaySpeed speed, std::function<void()> resume)
    : io_(io), speed_(speed), resume_(std::move(resume)), timer_(io) {}

bool PlaybackPacer::due(std::int64_t record_time_ns) {
  if (!clock_started_) {
    clock_started_ = true;
    first_time_ns_ = record_time_ns;
    wall_start_ = std::chrono::steady_clock::now();
  }
  if (speed_.max) return true;
  const double elapsed_ns = static_cast<double>(record_time_ns - first_time_ns_);
  const auto due_at = wall_start_ + std::chrono::nanoseconds(static_cast<std::int64_t>(elapsed_ns / speed_.factor));
  // Waking for every frame of a 7 kHz bus would cost more than the frames; a record up to a
  // millisecond early is as good as on time for a replay.
  if (due_at <= std::chrono::steady_clock::now() + std::chrono::milliseconds(1)) return true;
  timer_.expires_at(due_at);
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) resume_();
  });
  return false;
}

void PlaybackPacer::yield() {
  boost::asio::post(io_, [this] { resume_(); });
}

void PlaybackPacer::cancel() { timer_.cancel(); }

}  // namespace rimu::replay
