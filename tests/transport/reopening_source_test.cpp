// White-box: ReopeningSource's backoff with a device that opens and then hangs up (an slcan
// adapter that drops the line right after the set-up), and with one that delivers for a while
// first. Real Asio timers, a scripted device: the kernel device itself is the system tests'.
#include "drivers/transport/reopening_source.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <vector>

namespace rimu::drivers {
namespace {

using namespace std::chrono_literals;

// The device opens every time; once reading, it delivers `frames` frames 1 ms apart and then
// hangs up.
class ScriptedSource final : public ReopeningSource {
 public:
  struct Adapter final : Device {
    Adapter(boost::asio::io_context& io, RetryPolicy policy) : Device(io, policy), timer(io) {}
    boost::asio::steady_timer timer;
    bool open = false;
    int frames_per_open = 0;
    int frames_left = 0;

    std::string try_open() override {
      open = true;
      return {};
    }
    bool is_open() const override { return open; }
    void close() override {
      open = false;
      timer.cancel();
    }
    void start_reading() override {
      frames_left = frames_per_open;
      next();
    }
    void next() {
      timer.expires_after(1ms);
      timer.async_wait([self = shared_as<Adapter>()](const boost::system::error_code& ec) {
        if (ec || !self->attached() || !self->running()) return;
        if (self->frames_left-- > 0) {
          self->deliver(ReceivedFrame{});
          self->next();
        } else {
          self->fail("hung up");
        }
      });
    }
  };

  ScriptedSource(boost::asio::io_context& io, RetryPolicy policy, int frames_per_open)
      : ScriptedSource(std::make_shared<Adapter>(io, policy), frames_per_open) {}

 private:
  ScriptedSource(std::shared_ptr<Adapter> adapter, int frames_per_open) : ReopeningSource("scripted", 0, adapter) {
    adapter->frames_per_open = frames_per_open;
  }
};

std::vector<std::int64_t> retry_delays(int frames_per_open, RetryPolicy policy, int failures) {
  boost::asio::io_context io;
  ScriptedSource source(io, policy, frames_per_open);
  std::vector<std::int64_t> delays;
  source.on_status([&](const std::string&, const SourceStatus& s) {
    if (s.state == SourceState::retrying) delays.push_back(s.retry_in_ms);
  });
  source.start();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (static_cast<int>(delays.size()) < failures && std::chrono::steady_clock::now() < deadline) {
    io.run_one_for(50ms);
  }
  source.stop();
  EXPECT_EQ(source.counters().opens, source.counters().failures);
  return delays;
}

TEST(ReopeningSource, AnAdapterThatHangsUpRightAfterTheOpenBacksOffToTheCap) {
  // Before: the open reset the backoff, so every retry came after initial_ms (1, 1, 1, ...).
  const std::vector<std::int64_t> delays = retry_delays(0, RetryPolicy{1, 16, 1000}, 7);
  EXPECT_EQ(delays, (std::vector<std::int64_t>{1, 2, 4, 8, 16, 16, 16}));
}

TEST(ReopeningSource, AFewFramesBeforeTheHangUpDoNotForgiveIt) {
  // 3 frames over ~3 ms against 1 s of healthy frames needed.
  const std::vector<std::int64_t> delays = retry_delays(3, RetryPolicy{1, 16, 1000}, 6);
  EXPECT_EQ(delays, (std::vector<std::int64_t>{1, 2, 4, 8, 16, 16}));
}

TEST(ReopeningSource, FramesForLongerThanHealthyAfterResetTheBackoff) {
  // 40 frames 1 ms apart (at least 39 ms) against 10 ms needed: every reopen is quick again.
  const std::vector<std::int64_t> delays = retry_delays(40, RetryPolicy{1, 16, 10}, 3);
  EXPECT_EQ(delays, (std::vector<std::int64_t>{1, 1, 1}));
}

}  // namespace
}  // namespace rimu::drivers
