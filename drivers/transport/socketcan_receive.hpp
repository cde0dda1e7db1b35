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

// The socket's drop total now (SO_MEMINFO's SK_MEMINFO_DROPS, Linux 4.7+); nullopt when the
// kernel does not say. SO_RXQ_OVFL gives each frame the total at the time it was queued, so
// the frames dropped after the last queued one (the end of a burst that filled the queue)
// reach no frame's counter until another frame is queued, which may be never: this reads them
// once the queue is drained.
std::optional<std::uint32_t> socket_drop_total(int fd);

// Kernel drops from those cumulative totals (mod 2^32, as the kernel's counter wraps): each
// frame's counter and the socket's total after a drained read. A total at or behind the last
// one adds nothing: a frame queued before the drained read carries an older total. Pure.
class KernelDropCount {
 public:
  // The new drops this total shows.
  std::uint32_t observe(std::uint32_t total) {
    const std::uint32_t ahead = total - last_;
    if (ahead == 0 || ahead > kMaxStep) return 0;
    last_ = total;
    return ahead;
  }
  // A new socket counts from zero.
  void restart() { last_ = 0; }
  std::uint32_t last_total() const { return last_; }

 private:
  // "Behind" is a difference past half the counter's range.
  static constexpr std::uint32_t kMaxStep = 0x7FFFFFFFU;
  std::uint32_t last_ = 0;
};

}  // namespace rimu::drivers::socketcan
