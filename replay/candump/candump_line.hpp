#pragma once
// One line of a candump log (`candump -l`, read by `canplayer -I` and `log2asc`), both ways,
// byte-compatible with can-utils 2020.11 (lib.c sprint_canframe / parse_canframe, candump.c):
//
//   (1700000000.123456) can0 101#0A1B2C3D4E5F6001      standard frame
//   (1700000000.123456) can0 12345678#DEADBEEF         extended (8 hex digits)
//   (1700000000.123456) can0 123#R   123#R5            RTR, with the optional length
//   (1700000000.123456) can0 20000004#0004000000000000 error frame (CAN_ERR_FLAG in the ID)
//   (1700000000.123456) can0 123##1112233              CAN FD: flags nibble, then data
//   DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)
//
// Pure; no allocation per line.

#include <cstdint>
#include <string>
#include <string_view>

#include "drivers/can_frame.hpp"

namespace rimu::replay {

using drivers::CanFrame;

inline constexpr std::uint32_t kCanErrFlag = 0x20000000;  // linux/can.h CAN_ERR_FLAG
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFF;

enum class CandumpLineKind : std::uint8_t {
  frame,
  comment,    // first non-blank character '#'
  dropcount,  // candump's "DROPCOUNT: dropped N CAN frame(s) on '...' socket ..."
  blank,
  invalid,  // `error` says why
};

struct CandumpLine {
  CandumpLineKind kind = CandumpLineKind::invalid;
  std::int64_t time_ns = 0;
  std::string_view interface;  // points into the parsed text
  CanFrame frame;
  std::uint64_t dropped_frames = 0;  // for dropcount lines, when the count could be read
  const char* error = nullptr;       // for invalid lines: a static description
};

// Parses one line, without its '\n' (a trailing '\r' is tolerated). Timestamps must have 6
// (microseconds, as candump writes) or 9 (nanoseconds) decimals: can-utils reads the digits
// after the point as an integer, so any other count would mean something else to them. An
// optional last token R or T (the direction asc2log and newer candump append) is accepted
// and ignored.
CandumpLine parse_candump_line(std::string_view line);

enum class CandumpTimestamp : std::uint8_t { microseconds, nanoseconds };

// "101#0A1B2C3D4E5F6001": the frame as sprint_canframe prints it (uppercase, no separators;
// classic frames print at most 8 bytes, FD frames at most 64).
void append_candump_frame(std::string& out, const CanFrame& frame);
std::string format_candump_frame(const CanFrame& frame);

// A whole line, '\n' included: "(%010ld.%06ld) can0 101#...\n". Negative times are written
// as 0 (candump never writes them). Throws std::invalid_argument for an empty interface name
// or one containing white space, which no reader could split again.
void append_candump_line(std::string& out, std::int64_t time_ns, std::string_view interface, const CanFrame& frame,
                         CandumpTimestamp digits = CandumpTimestamp::microseconds);

}  // namespace rimu::replay
