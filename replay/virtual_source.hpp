#pragma once
// A frame source with no device behind it, for tests and offline replay: frames arrive with
// the timestamps they carry, either injected directly or read from a stream descriptor (one
// end of a socketpair, a pipe) as fixed-size records.

#include <array>
#include "drivers/transport/asio.hpp"
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "drivers/transport/frame_source.hpp"

namespace rimu::replay {

// One frame on the virtual source's stream, little-endian:
//   0..7 host_time_ns (int64)   8..11 id   12 flags (1 extended, 2 remote, 4 error, 8 fd)
//   13 length   14 fd_flags   15 kVirtualRecordMagic   16..79 data
inline constexpr std::size_t kVirtualRecordSize = 80;
inline constexpr std::uint8_t kVirtualRecordMagic = 0xA5;
using VirtualRecord = std::array<std::byte, kVirtualRecordSize>;

VirtualRecord to_virtual_record(const drivers::CanFrame& frame, std::int64_t host_time_ns);
// nullopt for a record whose magic byte, flags or length are wrong.
std::optional<drivers::CanFrame> from_virtual_record(std::span<const std::byte, kVirtualRecordSize> record,
                                                     std::int64_t& host_time_ns);

class VirtualSource final : public drivers::FrameSource {
 public:
  VirtualSource(boost::asio::io_context& io, std::string name, std::uint16_t index);
  ~VirtualSource() override;

  // Up at once; an attached stream starts being read.
  void start() override;
  void stop() override;

  // Delivers one frame now, in the caller's thread (which must be the io_context's, or the
  // io_context must not be running). Ignored unless started. drivers::ReceivedFrame::source is
  // overwritten with this source's index.
  void inject(const drivers::CanFrame& frame, std::int64_t host_time_ns);

  // Reads VirtualRecords from a stream descriptor, which the source takes over and closes.
  // The source goes down (no retry) at end of stream, on a read error, or on a bad record
  // (a stream of fixed-size records cannot resynchronise). Call before or after start().
  void attach_stream(int fd);

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace rimu::replay
