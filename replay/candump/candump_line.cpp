#include "replay/candump/candump_line.hpp"

#include <stdexcept>

namespace rimu::replay {
namespace {

constexpr std::uint32_t kCanSffMask = 0x7FF;
constexpr std::string_view kDropcountPrefix = "DROPCOUNT:";
constexpr char kHexUpper[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

CandumpLine invalid(const char* why) {
  CandumpLine l;
  l.kind = CandumpLineKind::invalid;
  l.error = why;
  return l;
}

// Reads a run of decimal digits into value; returns the count (0 if none, or -1 on overflow).
int read_decimal(std::string_view s, std::size_t& pos, std::uint64_t& value) {
  value = 0;
  int digits = 0;
  while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9') {
    const auto d = static_cast<std::uint64_t>(s[pos] - '0');
    if (value > (UINT64_MAX - d) / 10) return -1;
    value = value * 10 + d;
    ++pos;
    ++digits;
  }
  return digits;
}

// "N" in "DROPCOUNT: dropped N CAN frame...", 0 when the text is not candump's.
std::uint64_t read_dropcount(std::string_view line) {
  constexpr std::string_view kDropped = " dropped ";
  std::size_t pos = kDropcountPrefix.size();
  if (line.substr(pos, kDropped.size()) != kDropped) return 0;
  pos += kDropped.size();
  std::uint64_t n = 0;
  return read_decimal(line, pos, n) > 0 ? n : 0;
}

// Parses "101#...", "12345678#...", "123#R5", "123##1..." into out.
const char* parse_frame(std::string_view s, CanFrame& out) {
  const std::size_t hash = s.find('#');
  if (hash == std::string_view::npos) return "no '#' between identifier and data";
  if (hash != 3 && hash != 8) return "identifier must have 3 or 8 hex digits";
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(s[i]);
    if (v < 0) return "identifier is not hexadecimal";
    id = (id << 4U) | static_cast<std::uint32_t>(v);
  }
  if (hash == 3) {
    if (id > kCanSffMask) return "standard identifier above 0x7FF";
    out.id = id;
  } else if (id & kCanErrFlag) {
    if (id & ~(kCanErrFlag | kCanEffMask)) return "error frame identifier has EFF or RTR bits set";
    out.error = true;
    out.id = id & kCanEffMask;
  } else {
    if (id > kCanEffMask) return "extended identifier above 0x1FFFFFFF";
    out.extended = true;
    out.id = id;
  }

  std::size_t pos = hash + 1;
  std::size_t max_length = CanFrame::kMaxClassicData;
  if (pos < s.size() && (s[pos] == 'R' || s[pos] == 'r')) {
    if (out.error) return "error frames cannot be remote requests";
    out.remote = true;
    ++pos;
    if (pos < s.size()) {
      const int len = hex_value(s[pos]);
      if (len < 0 || len > 8) return "RTR length must be one digit 0..8";
      out.length = static_cast<std::uint8_t>(len);
      ++pos;
    }
    if (pos != s.size()) return "text after the RTR length";
    return nullptr;
  }
  if (pos < s.size() && s[pos] == '#') {
    ++pos;
    if (pos >= s.size()) return "CAN FD frame without its flags digit";
    const int flags = hex_value(s[pos]);
    if (flags < 0) return "CAN FD flags digit is not hexadecimal";
    out.fd = true;
    out.fd_flags = static_cast<std::uint8_t>(flags);
    max_length = CanFrame::kMaxFdData;
    ++pos;
  }
  std::size_t length = 0;
  while (pos < s.size()) {
    if (s[pos] == '.') {  // parse_canframe's optional byte separator
      ++pos;
      continue;
    }
    if (pos + 1 >= s.size()) return "odd number of data digits";
    const int hi = hex_value(s[pos]);
    const int lo = hex_value(s[pos + 1]);
    if (hi < 0 || lo < 0) return "data is not hexadecimal";
    if (length == max_length) {
      return out.fd ? "more than 64 data bytes" : "more than 8 data bytes (CAN FD needs '##')";
    }
    out.data[length++] = static_cast<std::uint8_t>((hi << 4) | lo);
    pos += 2;
  }
  out.length = static_cast<std::uint8_t>(length);
  return nullptr;
}

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int i = digits - 1; i >= 0; --i) out += kHexUpper[(value >> (4U * static_cast<unsigned>(i))) & 0xFU];
}

void append_padded_decimal(std::string& out, std::uint64_t value, int width) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  for (int i = n; i < width; ++i) out += '0';
  while (n > 0) out += digits[--n];
}

}  // namespace

CandumpLine parse_candump_line(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::size_t pos = 0;
  while (pos < line.size() && is_blank(line[pos])) ++pos;
  if (pos == line.size()) {
    CandumpLine l;
    l.kind = CandumpLineKind::blank;
    return l;
  }
  if (line[pos] == '#') {
    CandumpLine l;
    l.kind = CandumpLineKind::comment;
    return l;
  }
  if (line.substr(pos, kDropcountPrefix.size()) == kDropcountPrefix) {
    CandumpLine l;
    l.kind = CandumpLineKind::dropcount;
    l.dropped_frames = read_dropcount(line.substr(pos));
    return l;
  }
  if (line[pos] != '(') return invalid("does not start with '(' timestamp, '#' comment or DROPCOUNT");
  ++pos;

  std::uint64_t seconds = 0;
  std::uint64_t fraction = 0;
  const int second_digits = read_decimal(line, pos, seconds);
  if (second_digits <= 0) return invalid(second_digits < 0 ? "timestamp seconds overflow" : "timestamp has no seconds");
  if (pos >= line.size() || line[pos] != '.') return invalid("timestamp has no '.'");
  ++pos;
  const int fraction_digits = read_decimal(line, pos, fraction);
  if (fraction_digits != 6 && fraction_digits != 9) return invalid("timestamp needs 6 or 9 decimals");
  if (pos >= line.size() || line[pos] != ')') return invalid("timestamp is not closed by ')'");
  ++pos;
  constexpr std::uint64_t kMaxSeconds = INT64_MAX / 1'000'000'000 - 1;
  if (seconds > kMaxSeconds) return invalid("timestamp seconds out of range");

  CandumpLine l;
  l.time_ns = static_cast<std::int64_t>(seconds * 1'000'000'000 + (fraction_digits == 6 ? fraction * 1000 : fraction));

  auto next_token = [&](std::string_view& token) {
    while (pos < line.size() && is_blank(line[pos])) ++pos;
    const std::size_t start = pos;
    while (pos < line.size() && !is_blank(line[pos])) ++pos;
    token = line.substr(start, pos - start);
    return !token.empty();
  };
  if (pos >= line.size() || !is_blank(line[pos])) return invalid("no blank after the timestamp");
  std::string_view interface;
  std::string_view frame_text;
  if (!next_token(interface)) return invalid("no interface name");
  if (!next_token(frame_text)) return invalid("no frame after the interface name");
  std::string_view extra;
  if (next_token(extra)) {
    if (extra != "R" && extra != "T") return invalid("unexpected text after the frame");
    std::string_view more;
    if (next_token(more)) return invalid("unexpected text after the frame");
  }
  if (const char* why = parse_frame(frame_text, l.frame)) return invalid(why);
  l.kind = CandumpLineKind::frame;
  l.interface = interface;
  return l;
}

void append_candump_frame(std::string& out, const CanFrame& frame) {
  if (frame.error) {
    append_hex(out, (frame.id & kCanEffMask) | kCanErrFlag, 8);
  } else if (frame.extended) {
    append_hex(out, frame.id & kCanEffMask, 8);
  } else {
    append_hex(out, frame.id & kCanSffMask, 3);
  }
  out += '#';
  // sprint_canframe: RTR only exists for classic frames, and shows a non-zero length digit.
  if (!frame.fd && frame.remote) {
    out += 'R';
    if (frame.length > 0 && frame.length <= CanFrame::kMaxClassicData) {
      out += static_cast<char>('0' + frame.length);
    }
    return;
  }
  std::size_t length = frame.length;
  if (frame.fd) {
    out += '#';
    out += kHexUpper[frame.fd_flags & 0xFU];
    if (length > CanFrame::kMaxFdData) length = CanFrame::kMaxFdData;
  } else if (length > CanFrame::kMaxClassicData) {
    length = CanFrame::kMaxClassicData;
  }
  for (std::size_t i = 0; i < length; ++i) append_hex(out, frame.data[i], 2);
}

std::string format_candump_frame(const CanFrame& frame) {
  std::string out;
  append_candump_frame(out, frame);
  return out;
}

void append_candump_line(std::string& out, std::int64_t time_ns, std::string_view interface, const CanFrame& frame,
                         CandumpTimestamp digits) {
  if (interface.empty()) throw std::invalid_argument("candump line needs an interface name");
  for (const char c : interface) {
    if (is_blank(c) || c == '\n' || c == '\r') {
      throw std::invalid_argument("interface name '" + std::string(interface) + "' contains white space");
    }
  }
  const auto t = static_cast<std::uint64_t>(time_ns < 0 ? 0 : time_ns);
  out += '(';
  append_padded_decimal(out, t / 1'000'000'000, 10);
  out += '.';
  if (digits == CandumpTimestamp::microseconds) {
    append_padded_decimal(out, (t % 1'000'000'000) / 1000, 6);
  } else {
    append_padded_decimal(out, t % 1'000'000'000, 9);
  }
  out += ") ";
  out += interface;
  out += ' ';
  append_candump_frame(out, frame);
  out += '\n';
}

}  // namespace rimu::replay
