// White-box: the SocketCAN receive path below the source. struct can_frame / canfd_frame
// conversion, recvmsg with control messages on an AF_UNIX datagram socketpair (which carries
// SCM_TIMESTAMPNS exactly as CAN_RAW does), a hand-built SO_RXQ_OVFL control message, and the
// drop counters on a loopback UDP socket that overflows.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <ctime>

#include "drivers/transport/can_raw_protocol.hpp"
#include "drivers/transport/socketcan_receive.hpp"

namespace rimu::drivers::socketcan {
namespace {

std::int64_t now_ns() {
  struct timespec ts {};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

template <typename T>
std::span<const std::byte> bytes_of(const T& value) {
  return std::as_bytes(std::span<const T, 1>(&value, 1));
}

TEST(KernelFrame, ClassicStandardExtendedRemoteError) {
  struct can_frame k {};
  k.can_id = 0x101;
  k.len = 8;
  for (int i = 0; i < 8; ++i) k.data[i] = static_cast<__u8>(i + 1);
  auto f = frame_from_kernel_bytes(bytes_of(k));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->id, 0x101U);
  EXPECT_FALSE(f->extended || f->remote || f->error || f->fd);
  EXPECT_EQ(f->length, 8);
  EXPECT_EQ(f->data[7], 8);

  k.can_id = 0x12345678 | CAN_EFF_FLAG;
  f = frame_from_kernel_bytes(bytes_of(k));
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->extended);
  EXPECT_EQ(f->id, 0x12345678U);

  k.can_id = 0x123 | CAN_RTR_FLAG;
  k.len = 2;
  f = frame_from_kernel_bytes(bytes_of(k));
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->remote);
  EXPECT_EQ(f->id, 0x123U);
  EXPECT_EQ(f->length, 2);

  k.can_id = CAN_ERR_FLAG | 0x44;
  k.len = 8;
  f = frame_from_kernel_bytes(bytes_of(k));
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->error);
  EXPECT_FALSE(f->extended);
  EXPECT_EQ(f->id, 0x44U);

  k.len = 9;
  EXPECT_FALSE(frame_from_kernel_bytes(bytes_of(k)));
}

TEST(KernelFrame, CanFdWithFlagsAndWrongSizes) {
  struct canfd_frame k {};
  k.can_id = 0x101;
  k.len = 64;
  k.flags = CANFD_BRS | CANFD_ESI | CANFD_FDF;
  k.data[63] = 0xEE;
  const auto f = frame_from_kernel_bytes(bytes_of(k));
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->fd);
  EXPECT_EQ(f->fd_flags, CANFD_BRS | CANFD_ESI);  // FDF is implied by fd
  EXPECT_EQ(f->length, 64);
  EXPECT_EQ(f->data[63], 0xEE);
  const std::byte odd[20]{};
  EXPECT_FALSE(frame_from_kernel_bytes(std::span<const std::byte>(odd, 20)));
  EXPECT_FALSE(frame_from_kernel_bytes({}));
}

struct DatagramPair : ::testing::Test {
  int fds[2]{-1, -1};
  void SetUp() override {
    ASSERT_EQ(::socketpair(AF_UNIX, SOCK_DGRAM, 0, fds), 0);
    const int on = 1;
    ASSERT_EQ(::setsockopt(fds[0], SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on), 0);
  }
  void TearDown() override {
    ::close(fds[0]);
    ::close(fds[1]);
  }
};

TEST_F(DatagramPair, ReceivesAFrameWithTheKernelTimestamp) {
  struct can_frame k {};
  k.can_id = 0x105;
  k.len = 8;
  k.data[0] = 0x5A;
  const std::int64_t before = now_ns();
  ASSERT_EQ(::send(fds[1], &k, sizeof k, 0), static_cast<ssize_t>(sizeof k));
  const KernelReceive r = receive_kernel_frame(fds[0]);
  const std::int64_t after = now_ns();
  ASSERT_EQ(r.outcome, ReceiveOutcome::frame);
  EXPECT_EQ(r.frame.id, 0x105U);
  EXPECT_EQ(r.frame.data[0], 0x5A);
  EXPECT_EQ(r.bytes, sizeof k);
  EXPECT_FALSE(r.truncated);
  EXPECT_GE(r.kernel_time_ns, before);
  EXPECT_LE(r.kernel_time_ns, after);
  EXPECT_FALSE(r.drop_counter.has_value());
}

TEST_F(DatagramPair, NothingQueuedIsWouldBlock) {
  EXPECT_EQ(receive_kernel_frame(fds[0]).outcome, ReceiveOutcome::would_block);
}

TEST_F(DatagramPair, WrongSizesAreMalformedAndOversizeIsTruncated) {
  const std::byte small[5]{};
  ASSERT_EQ(::send(fds[1], small, sizeof small, 0), 5);
  KernelReceive r = receive_kernel_frame(fds[0]);
  EXPECT_EQ(r.outcome, ReceiveOutcome::malformed);
  EXPECT_FALSE(r.truncated);
  const std::byte big[200]{};
  ASSERT_EQ(::send(fds[1], big, sizeof big, 0), 200);
  r = receive_kernel_frame(fds[0]);
  EXPECT_EQ(r.outcome, ReceiveOutcome::malformed);
  EXPECT_TRUE(r.truncated);
}

TEST_F(DatagramPair, AClosedDescriptorIsAFailureNotACrash) {
  const int fd = ::dup(fds[0]);
  ::close(fd);
  const KernelReceive r = receive_kernel_frame(fd);
  EXPECT_EQ(r.outcome, ReceiveOutcome::failed);
  EXPECT_EQ(r.error, EBADF);
}

TEST(ReceiveControls, ReadsTimestampAndDropCounter) {
  alignas(::cmsghdr) std::byte control[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(__u32))]{};
  ASSERT_EQ(sizeof control, receive_control_space());
  ::msghdr msg{};
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  ::cmsghdr* c = CMSG_FIRSTHDR(&msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_TIMESTAMPNS;
  c->cmsg_len = CMSG_LEN(sizeof(struct timespec));
  const struct timespec ts { 1'700'000'000, 123'456'789 };
  std::memcpy(CMSG_DATA(c), &ts, sizeof ts);
  c = CMSG_NXTHDR(&msg, c);
  ASSERT_NE(c, nullptr);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SO_RXQ_OVFL;
  c->cmsg_len = CMSG_LEN(sizeof(__u32));
  const __u32 drops = 17;
  std::memcpy(CMSG_DATA(c), &drops, sizeof drops);

  KernelReceive r;
  read_receive_controls(msg, r);
  EXPECT_EQ(r.kernel_time_ns, 1'700'000'000'123'456'789);
  ASSERT_TRUE(r.drop_counter.has_value());
  EXPECT_EQ(*r.drop_counter, 17U);
}

TEST(KernelDropCount, AddsWhatEachTotalIsAheadAndIgnoresOlderTotals) {
  KernelDropCount count;
  EXPECT_EQ(count.observe(0), 0U);
  EXPECT_EQ(count.observe(5), 5U);
  EXPECT_EQ(count.observe(5), 0U);
  EXPECT_EQ(count.observe(3), 0U);  // a frame queued before the drained read: older
  EXPECT_EQ(count.last_total(), 5U);
  EXPECT_EQ(count.observe(9), 4U);
  // The kernel's counter wraps at 2^32; unsigned differences follow it.
  KernelDropCount wrapping;
  EXPECT_EQ(wrapping.observe(0x70000000U), 0x70000000U);
  EXPECT_EQ(wrapping.observe(0xE0000000U), 0x70000000U);
  EXPECT_EQ(wrapping.observe(0x00000010U), 0x20000010U);
  wrapping.restart();
  EXPECT_EQ(wrapping.observe(2), 2U);
}

// The kernel's drop accounting on a real socket: UDP on loopback keeps the same counters as
// CAN_RAW (sk_drops, SO_RXQ_OVFL's per-frame total at queueing, SO_MEMINFO) and, unlike an
// AF_UNIX pair, drops instead of blocking the sender when the receiver's queue is full.
TEST(KernelDrops, TheBurstDroppedAfterTheLastQueuedFrameIsCountedOnceDrained) {
  const int rx = ::socket(AF_INET, SOCK_DGRAM, 0);
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(rx, 0);
  ASSERT_GE(tx, 0);
  const int on = 1;
  const int small = 1;  // the kernel raises it to its minimum: a few datagrams fit
  ASSERT_EQ(::setsockopt(rx, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on), 0);
  ASSERT_EQ(::setsockopt(rx, SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
  ::sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(rx, reinterpret_cast<const ::sockaddr*>(&address), sizeof address), 0);
  ::socklen_t length = sizeof address;
  ASSERT_EQ(::getsockname(rx, reinterpret_cast<::sockaddr*>(&address), &length), 0);

  // One burst with no read in between: the first datagrams are queued before any drop (their
  // counters say 0), the rest are dropped after the last queued one.
  constexpr int kSent = 64;
  struct can_frame k {};
  k.can_id = 0x101;
  k.len = 8;
  for (int i = 0; i < kSent; ++i) {
    ASSERT_EQ(::sendto(tx, &k, sizeof k, 0, reinterpret_cast<const ::sockaddr*>(&address), sizeof address),
              static_cast<ssize_t>(sizeof k));
  }
  KernelDropCount count;
  std::uint64_t from_frames = 0;
  int received = 0;
  for (;;) {
    const KernelReceive r = receive_kernel_frame(rx);
    if (r.outcome != ReceiveOutcome::frame) {
      ASSERT_EQ(r.outcome, ReceiveOutcome::would_block);
      break;
    }
    ++received;
    if (r.drop_counter) from_frames += count.observe(*r.drop_counter);
  }
  ASSERT_GT(received, 0);
  ASSERT_LT(received, kSent) << "no drops: the receive buffer held the whole burst";
  const auto dropped = static_cast<std::uint64_t>(kSent - received);
  // The frames' counters alone miss the burst: every frame read was queued before it.
  EXPECT_LT(from_frames, dropped);
  // The socket's total, read once drained, has it all.
  const std::optional<std::uint32_t> total = socket_drop_total(rx);
  ASSERT_TRUE(total.has_value());
  EXPECT_EQ(*total, dropped);
  EXPECT_EQ(from_frames + count.observe(*total), dropped);
  ::close(rx);
  ::close(tx);
}

TEST(KernelDrops, NoTotalFromADescriptorThatIsNoSocket) { EXPECT_FALSE(socket_drop_total(-1).has_value()); }

TEST(CanRawProtocol, NamesTheKernelProtocol) {
  const CanRawProtocol p;
  EXPECT_EQ(p.family(), PF_CAN);
  EXPECT_EQ(p.type(), SOCK_RAW);
  EXPECT_EQ(p.protocol(), CAN_RAW);
  const CanEndpoint e(7);
  EXPECT_EQ(e.size(), sizeof(::sockaddr_can));
  EXPECT_EQ(e.interface_index(), 7);
  EXPECT_EQ(e.data()->sa_family, AF_CAN);
}

}  // namespace
}  // namespace rimu::drivers::socketcan
