#pragma once
// One recvmsg() on a CAN_RAW socket, with what its control messages say: the kernel's
// receive time (SO_TIMESTAMPNS) and the socket's drop counter (SO_RXQ_OVFL). A plain read
// would lose both. Free of <linux/can.h>; tested white-box on AF_UNIX sockets, which carry
// SCM_TIMESTAMPNS the same way.

#include <sys/socket.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "drivers/can_frame.hpp"

namespace rimu::drivers::socketcan {

enum class ReceiveOutcome : std::uint8_t {
  frame,        // a frame was read
  would_block,  // nothing queued
  malformed,    // a datagram of neither CAN_MTU nor CANFD_MTU bytes, or a bad length field
  device_gone,  // ENETDOWN / ENODEV: the interface went down or away
  failed,       // any other error (errno in `error`)
};

struct KernelReceive {
  ReceiveOutcome outcome = ReceiveOutcome::would_block;
  CanFrame frame;
  std::int64_t kernel_time_ns = 0;            // 0 when no SCM_TIMESTAMPNS came with it
  std::optional<std::uint32_t> drop_counter;  // SO_RXQ_OVFL: the socket's total drops so far
  bool truncated = false;                     // MSG_TRUNC or MSG_CTRUNC was set
  int error = 0;
  std::size_t bytes = 0;
};

// Reads one datagram without blocking.
KernelReceive receive_kernel_frame(int fd);

// The control messages of a received msghdr, into `out`.
void read_receive_controls(const ::msghdr& message, KernelReceive& out);

// struct can_frame (16 bytes) or struct canfd_frame (72 bytes) as the kernel delivers them.
std::optional<CanFrame> frame_from_kernel_bytes(std::span<const std::byte> datagram);

// The control buffer size recvmsg needs for one timestamp and one drop counter.
std::size_t receive_control_space();

}  // namespace rimu::drivers::socketcan
