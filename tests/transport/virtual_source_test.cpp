// Black-box: the virtual source, by direct injection and over a real socketpair read inside
// the io_context, feeding the router into NodeSamples.
#include "replay/virtual_source.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <vector>

#include "drivers/transport/sample_codec.hpp"
#include "drivers/transport/sample_router.hpp"

namespace rimu::drivers {
namespace {

using namespace std::chrono_literals;
using replay::from_virtual_record;
using replay::to_virtual_record;
using replay::VirtualRecord;
using replay::VirtualSource;

CanFrame sample_frame(int node, std::uint8_t counter) {
  NodeSample s;
  s.node = node;
  s.has_value = true;
  s.specific_force_mps2 = -9.80665 + node;
  s.node_time_us = 5000U * counter;
  s.counter = counter;
  return encode_sample(s, NodeIdMap{});
}

// Writes all of `bytes` to fd in chunks of `chunk` bytes, as a slow peer would.
void write_in_chunks(int fd, const std::vector<std::byte>& bytes, std::size_t chunk) {
  for (std::size_t off = 0; off < bytes.size(); off += chunk) {
    const std::size_t n = std::min(chunk, bytes.size() - off);
    ASSERT_EQ(::write(fd, bytes.data() + off, n), static_cast<ssize_t>(n));
    if (off % (chunk * 16) == 0) std::this_thread::sleep_for(1ms);
  }
}

TEST(VirtualSource, InjectedFramesKeepTheirTimestampsAndGetTheSourceIndex) {
  boost::asio::io_context io;
  VirtualSource source(io, "replay", 3);
  std::vector<ReceivedFrame> got;
  source.on_frame([&](const ReceivedFrame& f) { got.push_back(f); });
  source.inject(sample_frame(1, 0), 1);  // not started: ignored
  source.start();
  EXPECT_EQ(source.status().state, SourceState::up);
  source.inject(sample_frame(1, 1), 1'700'000'000'000'000'001);
  source.inject(sample_frame(2, 1), 1'700'000'000'000'000'002);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].frame, sample_frame(1, 1));
  EXPECT_EQ(got[0].host_time_ns, 1'700'000'000'000'000'001);
  EXPECT_EQ(got[1].source, 3);
  EXPECT_EQ(source.counters().frames, 2U);
  source.stop();
  EXPECT_EQ(source.status().state, SourceState::stopped);
}

TEST(VirtualSource, RecordRoundTripForEveryKindOfFrame) {
  CanFrame fd;
  fd.fd = true;
  fd.fd_flags = 1;
  fd.id = 0x123;
  fd.length = 64;
  for (std::size_t i = 0; i < 64; ++i) fd.data[i] = static_cast<std::uint8_t>(i);
  CanFrame err;
  err.error = true;
  err.id = 0x44;
  err.length = 8;
  CanFrame rtr;
  rtr.remote = true;
  rtr.extended = true;
  rtr.id = 0x1FFFFFFF;
  for (const CanFrame& f : {sample_frame(7, 15), fd, err, rtr}) {
    const VirtualRecord r = to_virtual_record(f, -5);
    std::int64_t t = 0;
    const auto back = from_virtual_record(r, t);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, f);
    EXPECT_EQ(t, -5);
  }
  VirtualRecord bad = to_virtual_record(fd, 0);
  bad[15] = std::byte{0};
  std::int64_t t = 0;
  EXPECT_FALSE(from_virtual_record(bad, t).has_value());
  bad = to_virtual_record(fd, 0);
  bad[13] = std::byte{65};
  EXPECT_FALSE(from_virtual_record(bad, t).has_value());
}

TEST(VirtualSource, ReadsRecordsFromASocketpairInsideTheIoContext) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);

  constexpr int kSamples = 700;  // 100 epochs of seven nodes
  std::vector<std::byte> bytes;
  std::vector<ReceivedFrame> sent;
  for (int i = 0; i < kSamples; ++i) {
    const int node = 1 + i % 7;
    const CanFrame f = sample_frame(node, static_cast<std::uint8_t>((i / 7) % 16));
    const std::int64_t t = 1'700'000'000'000'000'000 + std::int64_t{i} * 1'428'571;
    const VirtualRecord r = to_virtual_record(f, t);
    bytes.insert(bytes.end(), r.begin(), r.end());
    sent.push_back(ReceivedFrame{f, t, 0});
  }

  boost::asio::io_context io;
  VirtualSource source(io, "socketpair", 0);
  std::vector<NodeSample> samples;
  SampleRouter router(NodeIdMap{}, NodeSourceSelection::all_on("socketpair", 7), {"socketpair"},
                      [&](const NodeSample& s) { samples.push_back(s); });
  std::vector<ReceivedFrame> got;
  source.on_frame([&](const ReceivedFrame& f) {
    got.push_back(f);
    router.route(f);
  });
  std::vector<SourceStatus> statuses;
  source.on_status([&](const std::string&, const SourceStatus& s) { statuses.push_back(s); });
  source.attach_stream(fds[0]);
  source.start();

  // 37-byte chunks: records arrive split at every offset within a record.
  std::thread writer([&] {
    write_in_chunks(fds[1], bytes, 37);
    ::close(fds[1]);
  });
  io.run_for(10s);  // returns as soon as the source has nothing left to wait for
  writer.join();

  EXPECT_EQ(got, sent);
  ASSERT_EQ(samples.size(), static_cast<std::size_t>(kSamples));
  EXPECT_EQ(samples[8].node, 2);
  EXPECT_EQ(samples[8].counter, 1);
  EXPECT_EQ(samples[8].host_time_ns, sent[8].host_time_ns);
  EXPECT_EQ(source.counters().bytes, bytes.size());
  EXPECT_EQ(source.counters().malformed, 0U);
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses.back().state, SourceState::down);
  EXPECT_EQ(statuses.back().error, "socketpair: end of stream");
}

TEST(VirtualSource, ABadRecordTakesTheStreamDown) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
  boost::asio::io_context io;
  VirtualSource source(io, "corrupt", 0);
  int frames = 0;
  source.on_frame([&](const ReceivedFrame&) { ++frames; });
  source.start();
  source.attach_stream(fds[0]);
  VirtualRecord good = to_virtual_record(sample_frame(1, 1), 1);
  VirtualRecord bad = good;
  bad[15] = std::byte{0x5A};
  ASSERT_EQ(::write(fds[1], good.data(), good.size()), static_cast<ssize_t>(good.size()));
  ASSERT_EQ(::write(fds[1], bad.data(), bad.size()), static_cast<ssize_t>(bad.size()));
  ASSERT_EQ(::write(fds[1], good.data(), good.size()), static_cast<ssize_t>(good.size()));
  io.run_for(5s);
  ::close(fds[1]);
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(source.counters().malformed, 1U);
  EXPECT_EQ(source.status().state, SourceState::down);
  EXPECT_EQ(source.status().error, "corrupt: bad record (magic byte, flags or length) after 1 frames");
}

TEST(VirtualSource, APartialRecordAtTheEndIsCounted) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
  boost::asio::io_context io;
  VirtualSource source(io, "short", 0);
  source.attach_stream(fds[0]);
  source.start();
  const VirtualRecord r = to_virtual_record(sample_frame(1, 1), 1);
  ASSERT_EQ(::write(fds[1], r.data(), r.size()), static_cast<ssize_t>(r.size()));
  ASSERT_EQ(::write(fds[1], r.data(), 10), 10);
  ::close(fds[1]);
  io.run_for(5s);
  EXPECT_EQ(source.counters().frames, 1U);
  EXPECT_EQ(source.counters().malformed, 1U);
  EXPECT_EQ(source.status().state, SourceState::down);
}

TEST(VirtualSource, StoppingFromInsideTheCallbackStopsDelivery) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
  boost::asio::io_context io;
  VirtualSource source(io, "stopper", 0);
  int frames = 0;
  source.on_frame([&](const ReceivedFrame&) {
    ++frames;
    source.stop();
  });
  source.attach_stream(fds[0]);
  source.start();
  for (int i = 0; i < 5; ++i) {
    const VirtualRecord r = to_virtual_record(sample_frame(1, 1), i);
    ASSERT_EQ(::write(fds[1], r.data(), r.size()), static_cast<ssize_t>(r.size()));
  }
  io.run_for(5s);
  ::close(fds[1]);
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(source.status().state, SourceState::stopped);
}

}  // namespace
}  // namespace rimu::drivers
