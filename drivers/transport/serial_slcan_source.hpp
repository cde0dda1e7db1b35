#pragma once
// A serial slcan (Lawicel) adapter as a frame source: libserialport opens and configures the
// port, its file descriptor joins the io_context, SlcanParser turns bytes into frames. The
// receive time is the host's read time (CLOCK_REALTIME), as protocol.md says.

#include "drivers/transport/asio.hpp"
#include <cstdint>
#include <memory>
#include <string>

#include "drivers/transport/reopening_source.hpp"
#include "drivers/transport/retry_backoff.hpp"
#include "drivers/transport/slcan_encoder.hpp"
#include "drivers/transport/slcan_parser.hpp"

namespace rimu::drivers {

struct SerialSlcanConfig {
  std::string port;   // "/dev/ttyUSB0"
  int baud = 115200;  // 8N1, no flow control
  SlcanBitrate bitrate = kDefaultSlcanBitrate;
  RetryPolicy retry;
  // The C/Sn/O sequence is written without blocking; what the tty does not take at once must
  // be written within this, or the port counts as failed.
  int setup_write_timeout_ms = 500;
};

class SerialSlcanSource final : public ReopeningSource {
 public:
  SerialSlcanSource(boost::asio::io_context& io, SerialSlcanConfig config, std::uint16_t index);

  // The parser's counts: frames, adapter replies, dropped lines by reason (cumulative over
  // reconnects).
  const SlcanCounters& slcan_counters() const;

 private:
  struct Impl;
  SerialSlcanSource(std::shared_ptr<Impl> impl, std::uint16_t index);
  std::shared_ptr<Impl> impl_;
};

}  // namespace rimu::drivers
