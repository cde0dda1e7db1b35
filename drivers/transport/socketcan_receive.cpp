#include "drivers/transport/socketcan_receive.hpp"

#include <linux/can.h>
#include <linux/sock_diag.h>
#include <sys/uio.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace rimu::drivers::socketcan {
namespace {

constexpr std::size_t kControlSpace = CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(std::uint32_t));

}  // namespace

std::size_t receive_control_space() { return kControlSpace; }

std::optional<std::uint32_t> socket_drop_total(int fd) {
  std::uint32_t meminfo[SK_MEMINFO_VARS] = {};
  ::socklen_t length = sizeof meminfo;
  if (::getsockopt(fd, SOL_SOCKET, SO_MEMINFO, meminfo, &length) != 0) return std::nullopt;
  if (length < (SK_MEMINFO_DROPS + 1) * sizeof(std::uint32_t)) return std::nullopt;  // a kernel before 4.7
  return meminfo[SK_MEMINFO_DROPS];
}

std::optional<CanFrame> frame_from_kernel_bytes(std::span<const std::byte> datagram) {
  CanFrame f;
  canid_t can_id = 0;
  if (datagram.size() == CAN_MTU) {
    struct can_frame k {};
    std::memcpy(&k, datagram.data(), sizeof k);
    if (k.len > CAN_MAX_DLEN) return std::nullopt;
    can_id = k.can_id;
    f.length = k.len;
    std::memcpy(f.data.data(), k.data, k.len);
  } else if (datagram.size() == CANFD_MTU) {
    struct canfd_frame k {};
    std::memcpy(&k, datagram.data(), sizeof k);
    if (k.len > CANFD_MAX_DLEN) return std::nullopt;
    can_id = k.can_id;
    f.fd = true;
    f.fd_flags = static_cast<std::uint8_t>(k.flags & (CANFD_BRS | CANFD_ESI));
    f.length = k.len;
    std::memcpy(f.data.data(), k.data, k.len);
  } else {
    return std::nullopt;
  }
  if (can_id & CAN_ERR_FLAG) {
    f.error = true;
    f.id = can_id & CAN_ERR_MASK;
  } else if (can_id & CAN_EFF_FLAG) {
    f.extended = true;
    f.id = can_id & CAN_EFF_MASK;
  } else {
    f.id = can_id & CAN_SFF_MASK;
  }
  f.remote = !f.error && (can_id & CAN_RTR_FLAG) != 0;
  return f;
}

void read_receive_controls(const ::msghdr& message, KernelReceive& out) {
  // CMSG_NXTHDR takes a non-const msghdr in glibc; it only reads it.
  auto& msg = const_cast<::msghdr&>(message);
  for (::cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(struct timespec))) {
      struct timespec ts {};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      out.kernel_time_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
      out.drop_counter = drops;
    }
  }
}

KernelReceive receive_kernel_frame(int fd) {
  KernelReceive out;
  // One more byte than the largest frame we accept, so that anything larger (a CAN XL frame,
  // a stray datagram) shows as MSG_TRUNC rather than as a frame.
  alignas(struct canfd_frame) std::byte buffer[CANFD_MTU + 1];
  alignas(::cmsghdr) std::byte control[kControlSpace];
  ::iovec iov{buffer, sizeof buffer};
  ::msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;

  const ::ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT);
  if (n < 0) {
    out.error = errno;
    if (out.error == EAGAIN || out.error == EWOULDBLOCK || out.error == EINTR) {
      out.outcome = ReceiveOutcome::would_block;
    } else if (out.error == ENETDOWN || out.error == ENODEV || out.error == ENXIO) {
      out.outcome = ReceiveOutcome::device_gone;
    } else {
      out.outcome = ReceiveOutcome::failed;
    }
    return out;
  }
  out.bytes = static_cast<std::size_t>(n);
  out.truncated = (msg.msg_flags & (MSG_TRUNC | MSG_CTRUNC)) != 0;
  read_receive_controls(msg, out);
  if (msg.msg_flags & MSG_TRUNC) {
    out.outcome = ReceiveOutcome::malformed;
    return out;
  }
  const std::optional<CanFrame> frame = frame_from_kernel_bytes(std::span<const std::byte>(buffer, out.bytes));
  if (!frame) {
    out.outcome = ReceiveOutcome::malformed;
    return out;
  }
  out.frame = *frame;
  out.outcome = ReceiveOutcome::frame;
  return out;
}

}  // namespace rimu::drivers::socketcan
