#pragma once
// The playback clock of `rimud --replay` (a candump log or a health journal): a record is
// handed on when the wall time since the first record has caught up with its recorded time
// divided by --speed; until then a timer in the io_context waits for it, so a socket served
// at the same time stays responsive. The replays read and hand on; the pacing is here once.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string_view>

#include "drivers/transport/asio.hpp"

namespace rimu::replay {

struct ReplaySpeed {
  bool max = false;
  double factor = 1.0;  // when !max: recorded seconds per wall second

  // "1", "10", "0.5", "max". Throws std::invalid_argument naming the text.
  static ReplaySpeed parse(std::string_view text);
};

class PlaybackPacer {
 public:
  // resume runs in the io_context when playback should go on: after a record that came too
  // early is due, or after the other handlers have had their turn (yield()).
  PlaybackPacer(boost::asio::io_context& io, ReplaySpeed speed, std::function<void()> resume);

  // Whether the record stamped record_time_ns is due: true = hand it on now; false = resume
  // is scheduled for its due time and the caller returns. The first record asked about
  // starts the clock. Cannot fail; constant time.
  bool due(std::int64_t record_time_ns);
  // Ends a batch: resume runs again once the handlers already queued have run.
  void yield();
  // Cancels a scheduled resume (the timer's; a yield() already posted still runs resume).
  void cancel();

 private:
  boost::asio::io_context& io_;
  ReplaySpeed speed_;
  std::function<void()> resume_;
  boost::asio::steady_timer timer_;
  bool clock_started_ = false;
  std::int64_t first_time_ns_ = 0;
  std::chrono::steady_clock::time_point wall_start_;
};

}  // namespace rimu::replay
