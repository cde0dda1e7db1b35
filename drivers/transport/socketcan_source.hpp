#pragma once
// A SocketCAN interface (can0, vcan0, ...) as a frame source. The kernel side (CAN_RAW
// socket, filters, timestamps, drop counter) stays in the .cpp: this header is free of
// <linux/can.h>.

#include "drivers/transport/asio.hpp"
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/transport/reopening_source.hpp"
#include "drivers/transport/retry_backoff.hpp"

namespace rimu::drivers {

struct SocketCanConfig {
  std::string interface;  // "can0"
  // 11-bit identifiers to let through the kernel's can_filter (RTR and other DLCs on them
  // still arrive, to be counted). Empty = every frame.
  std::vector<std::uint32_t> accept_ids;
  bool error_frames = true;  // CAN_RAW_ERR_FILTER = every error class
  RetryPolicy retry;
  int max_frames_per_wakeup = 64;  // then yield to the other sources in the io_context
};

class SocketCanSource final : public ReopeningSource {
 public:
  SocketCanSource(boost::asio::io_context& io, SocketCanConfig config, std::uint16_t index);

  // Frames whose host time fell back to the host clock because no SCM_TIMESTAMPNS came.
  std::uint64_t frames_without_kernel_time() const;

 private:
  struct Impl;
  SocketCanSource(std::shared_ptr<Impl> impl, std::uint16_t index);
  std::shared_ptr<Impl> impl_;
};

}  // namespace rimu::drivers
