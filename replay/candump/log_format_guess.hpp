#pragma once
// What a file that held no candump log line at all probably is, from the lines the reader
// refused, and how to get a candump log from it. The formats are the ones CAN logs come in:
// candump's own screen format (no -l/-L), Vector ASC, slcan (LAWICEL) ASCII, CSV exports,
// PCAN TRC, JSON, binary captures (pcap, BLF, MF4). Pure; called once, after a replay read
// nothing it could use.

#include <cstdint>
#include <span>
#include <string_view>

namespace rimu::replay {

enum class LogFormat : std::uint8_t {
  candump_screen,   // "  can0  123   [8]  11 22 ..."
  candump_damaged,  // "(...) can0 ID#DATA" lines, every one with a defect
  vector_asc,
  slcan_ascii,
  csv,
  pcan_trc,
  json,
  binary,
  unknown_text,
};

struct LogFormatGuess {
  LogFormat format = LogFormat::unknown_text;
  const char* looks_like = "";  // "candump's screen format (candump without -l or -L)"
  const char* hint = "";        // what to do to get a candump log
};

// `lines` are refused lines' text (CandumpProblem::text; empty for an overlong line).
LogFormatGuess guess_log_format(std::span<const std::string_view> lines);

}  // namespace rimu::replay
