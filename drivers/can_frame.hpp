#pragma once
// A CAN frame as the rest of rimud sees it. Deliberately free of <linux/can.h>, so that the
// codec, the log reader and the tests build and run on kernels without SocketCAN.

#include <array>
#include <cstdint>

namespace rimu::drivers {

struct CanFrame {
  static constexpr std::size_t kMaxClassicData = 8;
  static constexpr std::size_t kMaxFdData = 64;

  std::uint32_t id = 0;       // 11 or 29 identifier bits; for error frames, the error class bits
  std::uint8_t length = 0;    // bytes of data: 0..8 classic, 0..64 CAN FD
  bool extended = false;      // 29-bit identifier
  bool remote = false;        // RTR: no data, a request
  bool error = false;         // CAN_ERR_FLAG frame: describes the bus, carries no sample
  bool fd = false;            // CAN FD frame
  std::uint8_t fd_flags = 0;  // CANFD_BRS / CANFD_ESI bits, as candump prints them
  std::array<std::uint8_t, kMaxFdData> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

// A frame together with the host's receive timestamp (the kernel's SO_TIMESTAMPNS, a log
// line's timestamp, or a test's). CLOCK_REALTIME nanoseconds.
struct ReceivedFrame {
  CanFrame frame;
  std::int64_t host_time_ns = 0;
  std::uint16_t source = 0;  // index of the source (interface or serial port) it came from

  friend bool operator==(const ReceivedFrame&, const ReceivedFrame&) = default;
};

}  // namespace rimu::drivers
