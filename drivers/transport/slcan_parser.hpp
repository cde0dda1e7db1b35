#pragma once
// A streaming parser for the Lawicel (slcan) ASCII protocol an adapter sends back: received
// frames (tIIIL.., TIIIIIIIIL.., rIIIL, RIIIIIIIIL, each with an optional 4-digit
// millisecond timestamp, ended by \r) and its replies to commands (\r = OK, \a = error,
// z / Z = transmit acknowledged). Bytes come in whatever chunks the serial port hands over;
// the parser keeps at most one line and resynchronises at the next \r after anything it
// cannot use.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "drivers/can_frame.hpp"

namespace rimu::drivers {

struct SlcanFrame {
  CanFrame frame;
  std::optional<std::uint16_t> timestamp_ms;  // the adapter's 0..59999 ms clock, when enabled

  friend bool operator==(const SlcanFrame&, const SlcanFrame&) = default;
};

enum class SlcanDropReason : std::uint8_t {
  unknown_line,   // first character is no frame or reply this parser knows
  malformed,      // a frame line with bad hex, a length digit > 8, or the wrong digit count
  bad_timestamp,  // timestamp digits above 59999
  overlong,       // longer than any valid line: discarded up to the next \r
  interrupted,    // a partial line cut short by a bell (the adapter's error reply)
  non_printable,  // a byte outside printable ASCII (other than \r, \n, \a) inside a line
};
inline constexpr std::size_t kSlcanDropReasonCount = 6;
const char* to_string(SlcanDropReason reason);

struct SlcanCounters {
  std::uint64_t frames = 0;
  std::uint64_t acks = 0;           // empty line: "\r" OK reply
  std::uint64_t transmit_acks = 0;  // "z\r" / "Z\r"
  std::uint64_t bells = 0;          // "\a": the adapter refused a command
  std::uint64_t bytes = 0;
  std::array<std::uint64_t, kSlcanDropReasonCount> dropped{};  // lines, by SlcanDropReason

  std::uint64_t dropped_total() const;
  std::uint64_t dropped_for(SlcanDropReason reason) const { return dropped[static_cast<std::size_t>(reason)]; }
};

class SlcanParser {
 public:
  // 'T' + 8 id + 1 length + 16 data + 4 timestamp: no valid line is longer.
  static constexpr std::size_t kMaxLineLength = 30;

  // Feeds a chunk; calls on_frame(const SlcanFrame&) for each complete frame line in it.
  template <typename OnFrame>
  void feed(std::span<const std::byte> bytes, OnFrame&& on_frame) {
    for (const std::byte b : bytes) {
      if (auto frame = push(b)) on_frame(*frame);
    }
  }

  // One byte; a frame when it completed a frame line.
  std::optional<SlcanFrame> push(std::byte b);

  // Forgets a partial line (after the port was reopened, say). Not counted as a drop.
  void reset() {
    length_ = 0;
    discarding_ = false;
  }

  const SlcanCounters& counters() const { return counters_; }

 private:
  std::optional<SlcanFrame> finish_line();
  void drop(SlcanDropReason reason) { ++counters_.dropped[static_cast<std::size_t>(reason)]; }

  std::array<char, kMaxLineLength> line_{};
  std::size_t length_ = 0;
  bool discarding_ = false;  // inside an overlong or broken line: skip to the next \r
  SlcanCounters counters_;
};

// Parses one complete line without its \r; for callers that already split lines.
// nullopt with *reason set when it is not a frame (reason untouched for replies).
std::optional<SlcanFrame> parse_slcan_frame_line(std::span<const char> line, SlcanDropReason* reason = nullptr);

}  // namespace rimu::drivers
