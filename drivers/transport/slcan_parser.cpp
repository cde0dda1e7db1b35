#include "drivers/transport/slcan_parser.hpp"

#include <numeric>

namespace rimu::drivers {
namespace {

constexpr char kCarriageReturn = '\r';
constexpr char kLineFeed = '\n';
constexpr char kBell = '\a';
constexpr std::uint16_t kMaxTimestamp_ms = 59999;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Reads `count` hex digits; false on a non-hex character.
bool read_hex(std::span<const char> text, std::size_t count, std::uint32_t& value) {
  value = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const int v = hex_value(text[i]);
    if (v < 0) return false;
    value = (value << 4U) | static_cast<std::uint32_t>(v);
  }
  return true;
}

}  // namespace

const char* to_string(SlcanDropReason reason) {
  switch (reason) {
    case SlcanDropReason::unknown_line: return "unknown line";
    case SlcanDropReason::malformed: return "malformed frame line";
    case SlcanDropReason::bad_timestamp: return "timestamp above 59999 ms";
    case SlcanDropReason::overlong: return "overlong line";
    case SlcanDropReason::interrupted: return "line interrupted by an error reply";
    case SlcanDropReason::non_printable: return "non-printable byte inside a line";
  }
  return "unknown reason";
}

std::uint64_t SlcanCounters::dropped_total() const {
  return std::accumulate(dropped.begin(), dropped.end(), std::uint64_t{0});
}

std::optional<SlcanFrame> parse_slcan_frame_line(std::span<const char> line, SlcanDropReason* reason) {
  auto fail = [&](SlcanDropReason r) -> std::optional<SlcanFrame> {
    if (reason) *reason = r;
    return std::nullopt;
  };
  if (line.empty()) return fail(SlcanDropReason::unknown_line);

  SlcanFrame out;
  std::size_t id_digits = 0;
  switch (line[0]) {
    case 't': id_digits = 3; break;
    case 'T':
      id_digits = 8;
      out.frame.extended = true;
      break;
    case 'r':
      id_digits = 3;
      out.frame.remote = true;
      break;
    case 'R':
      id_digits = 8;
      out.frame.extended = true;
      out.frame.remote = true;
      break;
    default: return fail(SlcanDropReason::unknown_line);
  }
  if (line.size() < 1 + id_digits + 1) return fail(SlcanDropReason::malformed);

  std::uint32_t id = 0;
  if (!read_hex(line.subspan(1), id_digits, id)) return fail(SlcanDropReason::malformed);
  if (id > (out.frame.extended ? 0x1FFFFFFFU : 0x7FFU)) return fail(SlcanDropReason::malformed);
  out.frame.id = id;

  const int length = hex_value(line[1 + id_digits]);
  if (length < 0 || length > 8) return fail(SlcanDropReason::malformed);
  out.frame.length = static_cast<std::uint8_t>(length);

  std::size_t pos = 2 + id_digits;
  // An RTR line carries a length but no data.
  const std::size_t data_digits = out.frame.remote ? 0 : 2 * static_cast<std::size_t>(length);
  const std::size_t rest = line.size() - pos;
  if (rest != data_digits && rest != data_digits + 4) return fail(SlcanDropReason::malformed);

  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    std::uint32_t byte = 0;
    if (!read_hex(line.subspan(pos), 2, byte)) return fail(SlcanDropReason::malformed);
    out.frame.data[i] = static_cast<std::uint8_t>(byte);
    pos += 2;
  }
  if (rest == data_digits + 4) {
    std::uint32_t stamp = 0;
    if (!read_hex(line.subspan(pos), 4, stamp)) return fail(SlcanDropReason::malformed);
    if (stamp > kMaxTimestamp_ms) return fail(SlcanDropReason::bad_timestamp);
    out.timestamp_ms = static_cast<std::uint16_t>(stamp);
  }
  return out;
}

std::optional<SlcanFrame> SlcanParser::push(std::byte b) {
  ++counters_.bytes;
  const auto c = static_cast<char>(b);
  if (c == kCarriageReturn) {
    if (discarding_) {
      discarding_ = false;
      length_ = 0;
      return std::nullopt;
    }
    return finish_line();
  }
  if (c == kBell) {
    ++counters_.bells;
    if (length_ != 0 && !discarding_) drop(SlcanDropReason::interrupted);
    length_ = 0;
    discarding_ = false;
    return std::nullopt;
  }
  if (c == kLineFeed && length_ == 0 && !discarding_) {
    return std::nullopt;  // some adapters end lines with \r\n; the \n alone means nothing
  }
  if (discarding_) return std::nullopt;
  if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7F) {
    drop(SlcanDropReason::non_printable);
    discarding_ = true;
    return std::nullopt;
  }
  if (length_ == kMaxLineLength) {
    drop(SlcanDropReason::overlong);
    discarding_ = true;
    return std::nullopt;
  }
  line_[length_++] = c;
  return std::nullopt;
}

std::optional<SlcanFrame> SlcanParser::finish_line() {
  const std::span<const char> line(line_.data(), length_);
  length_ = 0;
  if (line.empty()) {
    ++counters_.acks;
    return std::nullopt;
  }
  if (line.size() == 1 && (line[0] == 'z' || line[0] == 'Z')) {
    ++counters_.transmit_acks;
    return std::nullopt;
  }
  SlcanDropReason reason = SlcanDropReason::malformed;
  std::optional<SlcanFrame> frame = parse_slcan_frame_line(line, &reason);
  if (!frame) {
    drop(reason);
    return std::nullopt;
  }
  ++counters_.frames;
  return frame;
}

}  // namespace rimu::drivers
