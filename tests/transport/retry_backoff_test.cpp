#include "drivers/transport/retry_backoff.hpp"

#include <gtest/gtest.h>

namespace rimu::drivers {
namespace {

TEST(RetryBackoff, DoublesFromInitialUpToMaxAndResets) {
  RetryBackoff b(RetryPolicy{100, 1000});
  EXPECT_EQ(b.next_delay_ms(), 100);
  EXPECT_EQ(b.next_delay_ms(), 200);
  EXPECT_EQ(b.next_delay_ms(), 400);
  EXPECT_EQ(b.next_delay_ms(), 800);
  EXPECT_EQ(b.next_delay_ms(), 1000);
  EXPECT_EQ(b.next_delay_ms(), 1000);
  EXPECT_EQ(b.failures(), 6);
  b.reset();
  EXPECT_EQ(b.next_delay_ms(), 100);
}

TEST(RetryBackoff, DefaultScheduleIsDocumented) {
  RetryBackoff b;
  const std::int64_t expected[] = {100, 200, 400, 800, 1600, 3200, 5000, 5000};
  for (const std::int64_t e : expected) EXPECT_EQ(b.next_delay_ms(), e);
}

TEST(RetryBackoff, ManyFailuresDoNotOverflow) {
  RetryBackoff b(RetryPolicy{1, 5000});
  for (int i = 0; i < 10000; ++i) ASSERT_LE(b.next_delay_ms(), 5000);
}

// An adapter that opens and hangs up at once, for a minute of injected time: each attempt
// waits the delay, opens, and fails with no frame. Opening earns nothing, so the schedule
// climbs to the cap: 16 opens a minute with the defaults (resetting at each open, as before,
// was 600: one every 100 ms).
TEST(RetryBackoff, AnAdapterThatHangsUpAtOnceIsOpenedSixteenTimesAMinute) {
  RetryBackoff b;
  std::int64_t now_ms = 0;
  int opens = 0;
  while (true) {
    now_ms += b.next_delay_ms();
    if (now_ms > 60'000) break;
    b.opened();
    ++opens;
  }
  EXPECT_EQ(opens, 16);  // six by 6.3 s (100+200+...+3200), then one every 5 s
  EXPECT_EQ(b.failures(), 17);
}

TEST(RetryBackoff, ValidFramesSpanningHealthyAfterForgiveTheFailures) {
  RetryBackoff b(RetryPolicy{100, 5000, 5000});
  for (int i = 0; i < 6; ++i) (void)b.next_delay_ms();
  b.opened();
  b.valid_frame(1'000);
  b.valid_frame(5'999);  // 4.999 s of frames: not yet
  EXPECT_EQ(b.failures(), 6);
  b.valid_frame(6'000);
  EXPECT_EQ(b.failures(), 0);
  EXPECT_EQ(b.next_delay_ms(), 100);
}

TEST(RetryBackoff, AFailureOrAReopenStartsTheHealthySpanAgain) {
  RetryBackoff b(RetryPolicy{100, 5000, 5000});
  (void)b.next_delay_ms();
  b.opened();
  b.valid_frame(0);
  (void)b.next_delay_ms();  // failed after 4 s of frames
  b.opened();
  b.valid_frame(4'000);
  b.valid_frame(8'999);
  EXPECT_EQ(b.failures(), 2);  // the span counts from the first frame of this open
  b.opened();                  // reopened without a failure in between (stop and start)
  b.valid_frame(9'000);
  b.valid_frame(13'999);
  EXPECT_EQ(b.failures(), 2);
  b.valid_frame(14'000);
  EXPECT_EQ(b.failures(), 0);
}

}  // namespace
}  // namespace rimu::drivers
