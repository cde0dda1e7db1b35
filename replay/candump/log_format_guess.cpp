#include "replay/candump/log_format_guess.hpp"

#include <array>
#include <cctype>
#include <cstddef>

namespace rimu::replay {
namespace {

bool is_hex(char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; }
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
bool is_space(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_space(s.front()) || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (is_space(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string_view next_token(std::string_view& s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  std::size_t n = 0;
  while (n < s.size() && !is_space(s[n])) ++n;
  const std::string_view token = s.substr(0, n);
  s.remove_prefix(n);
  return token;
}

bool all_of(std::string_view s, bool (*predicate)(char)) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!predicate(c)) return false;
  }
  return true;
}

bool starts_with_word(std::string_view line, std::string_view word) {
  return line.size() >= word.size() && line.substr(0, word.size()) == word;
}

// candump.c's screen output: [timestamp] interface ID [DLC] data, e.g.
// "  can0  09F8027F   [8]  00 FC FF FF 00 00 FF FF" or "(1700000000.000100)  can0  123   [2]  01 02".
bool is_candump_screen(std::string_view line) {
  line = trim(line);
  if (!line.empty() && line.front() == '(') {
    const std::size_t close = line.find(')');
    if (close == std::string_view::npos) return false;
    line.remove_prefix(close + 1);
  }
  const std::string_view interface = next_token(line);
  const std::string_view id = next_token(line);
  const std::string_view dlc = next_token(line);
  return !interface.empty() && id.size() >= 3 && id.size() <= 8 && all_of(id, is_hex) && dlc.size() >= 3 &&
         dlc.front() == '[' && dlc.back() == ']' && all_of(dlc.substr(1, dlc.size() - 2), is_digit);
}

// "(...) iface ID#..." with something wrong: a candump log, damaged.
bool is_candump_like(std::string_view line) {
  line = trim(line);
  if (line.empty() || line.front() != '(') return false;
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return false;
  line.remove_prefix(close + 1);
  (void)next_token(line);
  return next_token(line).find('#') != std::string_view::npos;
}

// Vector ASC: its header keywords, or a data line "0.001 1 123 Rx d 8 01 02 ...".
bool is_vector_asc(std::string_view line) {
  line = trim(line);
  for (std::string_view word : {"date ", "base hex", "base dec", "Begin Triggerblock", "internal events logged",
                                "no internal events logged", "End TriggerBlock"}) {
    if (starts_with_word(line, word)) return true;
  }
  const std::string_view time = next_token(line);
  if (time.find('.') == std::string_view::npos || !is_digit(time.front())) return false;
  (void)next_token(line);  // channel
  (void)next_token(line);  // identifier
  const std::string_view direction = next_token(line);
  return direction == "Rx" || direction == "Tx";
}

// slcan (LAWICEL): t/T/r/R, the identifier (3 or 8 hex digits), the DLC, the data, an
// optional 4-digit timestamp; d/D/b/B for CAN FD.
bool is_slcan(std::string_view line) {
  line = trim(line);
  if (line.size() < 5) return false;
  const char kind = line.front();
  std::size_t id_digits = 0;
  if (kind == 't' || kind == 'r' || kind == 'd' || kind == 'b') {
    id_digits = 3;
  } else if (kind == 'T' || kind == 'R' || kind == 'D' || kind == 'B') {
    id_digits = 8;
  } else {
    return false;
  }
  const std::string_view rest = line.substr(1);
  if (rest.size() < id_digits + 1 || !all_of(rest, is_hex)) return false;
  if (kind == 'r' || kind == 'R' || kind == 'd' || kind == 'D' || kind == 'b' || kind == 'B') return true;
  const int dlc = rest[id_digits] - '0';
  if (dlc < 0 || dlc > 8) return false;
  const std::size_t data = rest.size() - id_digits - 1;
  return data == static_cast<std::size_t>(2 * dlc) || data == static_cast<std::size_t>(2 * dlc + 4);
}

bool is_csv(std::string_view line) {
  std::size_t commas = 0;
  for (char c : line) commas += c == ',' ? 1 : 0;
  return commas >= 3;
}

bool is_binary(std::string_view line) {
  std::size_t odd = 0;
  for (char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if (u == 0 || (u < 0x20 && u != '\t' && u != '\r')) ++odd;
  }
  return odd > 0;
}

constexpr LogFormatGuess kGuesses[] = {
    {LogFormat::candump_screen, "candump's screen format (candump run without -l or -L)",
     "record with `candump -L can0` (or -l, which writes a file), the log format rimud replays"},
    {LogFormat::candump_damaged, "a candump log whose every line has a defect (the lines below say which)",
     "fix or regenerate the log; the format is `(seconds.micro) interface ID#DATA`, as `candump -L` writes it"},
    {LogFormat::vector_asc, "a Vector ASC log", "convert it with can-utils: `asc2log -I FILE.asc -O FILE.log`"},
    {LogFormat::slcan_ascii, "slcan (LAWICEL) ASCII frames",
     "attach the adapter with `slcand` and record with `candump -L slcan0`, or let rimud read it live as a "
     "serial source (docs/transport.md)"},
    {LogFormat::csv, "a CSV export (python-can, SavvyCAN, a spreadsheet)",
     "export a candump log instead, or convert it: `python3 -m can.logconvert FILE.csv FILE.log` (python3-can)"},
    {LogFormat::pcan_trc, "a PCAN TRC trace",
     "convert it: `python3 -m can.logconvert FILE.trc FILE.log` (python3-can)"},
    {LogFormat::json, "JSON, but not a health journal (no HEALTH object first)",
     "rimud replays candump logs and its own health journals"},
    {LogFormat::binary, "binary data (a pcap, BLF or MF4 capture?), not a text log",
     "convert it to a candump log, e.g. `python3 -m can.logconvert FILE.blf FILE.log` (python3-can)"},
    {LogFormat::unknown_text, "text in no CAN log format rimud knows",
     "rimud replays candump logs: `(seconds.micro) interface ID#DATA` per line, as `candump -L` writes them"},
};

LogFormatGuess guess_of(LogFormat f) {
  for (const LogFormatGuess& g : kGuesses) {
    if (g.format == f) return g;
  }
  return kGuesses[std::size(kGuesses) - 1];
}

}  // namespace

LogFormatGuess guess_log_format(std::span<const std::string_view> lines) {
  // Each line votes for the first format it matches; the most votes win, so a header line or
  // two (ASC's "date", a CSV's column names) does not decide alone.
  std::array<std::size_t, std::size(kGuesses)> votes{};
  std::size_t overlong = 0;
  for (std::string_view line : lines) {
    if (line.empty()) {
      ++overlong;  // the reader keeps no text of a line past its length limit
      continue;
    }
    LogFormat f = LogFormat::unknown_text;
    if (is_binary(line)) {
      f = LogFormat::binary;
    } else if (is_candump_screen(line)) {
      f = LogFormat::candump_screen;
    } else if (is_candump_like(line)) {
      f = LogFormat::candump_damaged;
    } else if (starts_with_word(trim(line), ";$FILEVERSION") || starts_with_word(trim(line), ";$STARTTIME")) {
      f = LogFormat::pcan_trc;
    } else if (is_vector_asc(line)) {
      f = LogFormat::vector_asc;
    } else if (is_slcan(line)) {
      f = LogFormat::slcan_ascii;
    } else if (!trim(line).empty() && trim(line).front() == '{') {
      f = LogFormat::json;
    } else if (is_csv(line)) {
      f = LogFormat::csv;
    }
    ++votes[static_cast<std::size_t>(f)];
  }
  // Lines too long to be any text log's: binary without line breaks.
  votes[static_cast<std::size_t>(LogFormat::binary)] += overlong;
  std::size_t best = static_cast<std::size_t>(LogFormat::unknown_text);
  for (std::size_t i = 0; i < votes.size(); ++i) {
    if (votes[i] > votes[best]) best = i;
  }
  return guess_of(static_cast<LogFormat>(best));
}

}  // namespace rimu::replay
