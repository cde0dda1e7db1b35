// The replays' playback clock: records are due at their recorded time over --speed, counted
// from the first record; an early record schedules the replay's resume instead of blocking.
#include "replay/playback_pacer.hpp"

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace rimu::replay {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(PlaybackPacer, AtMaxSpeedEveryRecordIsDueAtOnce) {
  boost::asio::io_context io;
  int resumes = 0;
  PlaybackPacer pacer(io, ReplaySpeed::parse("max"), [&] { ++resumes; });
  EXPECT_TRUE(pacer.due(0));
  EXPECT_TRUE(pacer.due(3'600'000 * kMs));  // an hour of recording later
  io.run();
  EXPECT_EQ(resumes, 0);
}

TEST(PlaybackPacer, TheFirstRecordStartsTheClockWhateverItsTime) {
  boost::asio::io_context io;
  PlaybackPacer pacer(io, ReplaySpeed{false, 1.0}, [] {});
  EXPECT_TRUE(pacer.due(1'765'000'000'000 * kMs));
  EXPECT_TRUE(pacer.due(1'765'000'000'000 * kMs));
}

TEST(PlaybackPacer, AnEarlyRecordResumesTheReplayWhenItIsDue) {
  boost::asio::io_context io;
  int resumes = 0;
  // 400 ms of recording at speed 10: due 40 ms after the first record.
  PlaybackPacer pacer(io, ReplaySpeed{false, 10.0}, [&] { ++resumes; });
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(pacer.due(0));
  ASSERT_FALSE(pacer.due(400 * kMs));
  io.run();  // returns once the scheduled resume has run
  EXPECT_EQ(resumes, 1);
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(40));
  EXPECT_TRUE(pacer.due(400 * kMs));
}

TEST(PlaybackPacer, ARecordWithinAMillisecondOfItsTimeIsDueNow) {
  boost::asio::io_context io;
  PlaybackPacer pacer(io, ReplaySpeed{false, 1.0}, [] {});
  ASSERT_TRUE(pacer.due(0));
  EXPECT_TRUE(pacer.due(kMs / 2));
}

TEST(PlaybackPacer, CancelDropsTheScheduledResume) {
  boost::asio::io_context io;
  int resumes = 0;
  PlaybackPacer pacer(io, ReplaySpeed{false, 1.0}, [&] { ++resumes; });
  ASSERT_TRUE(pacer.due(0));
  ASSERT_FALSE(pacer.due(60'000 * kMs));
  pacer.cancel();
  io.run();
  EXPECT_EQ(resumes, 0);
}

TEST(PlaybackPacer, YieldResumesAfterTheHandlersAlreadyQueued) {
  boost::asio::io_context io;
  std::vector<int> order;
  PlaybackPacer pacer(io, ReplaySpeed::parse("1"), [&] { order.push_back(2); });
  boost::asio::post(io, [&] { order.push_back(1); });
  pacer.yield();
  io.run();
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(PlaybackPacer, SpeedTextIsAPositiveNumberOrMax) {
  EXPECT_TRUE(ReplaySpeed::parse("max").max);
  EXPECT_DOUBLE_EQ(ReplaySpeed::parse("0.5").factor, 0.5);
  EXPECT_THROW(ReplaySpeed::parse("0"), std::invalid_argument);
  EXPECT_THROW(ReplaySpeed::parse("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace rimu::replay
