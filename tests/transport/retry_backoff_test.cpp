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

}  // namespace
}  // namespace rimu::drivers
