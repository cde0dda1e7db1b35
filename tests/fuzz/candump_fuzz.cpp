// Fuzz target: candump log text (replay/candump). Arbitrary bytes go through the streaming
// CandumpReader and, line by line, through parse_candump_line; the two must agree, every
// count must add up, and every frame read must survive the writer and the parser again
// unchanged (what `rimud --record` writes, `rimud --replay` reads back).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "replay/candump/candump_line.hpp"
#include "replay/candump/candump_reader.hpp"
#include "replay/candump/log_format_guess.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using rimu::replay::CandumpLine;
using rimu::replay::CandumpLineKind;
using rimu::replay::CandumpReader;
using rimu::replay::CandumpRecord;
using rimu::replay::CanFrame;

constexpr std::size_t kProblemsKept = 8;

bool has_line_break(std::string_view s) {
  return s.find('\n') != std::string_view::npos || s.find('\r') != std::string_view::npos;
}

void check_frame_shape(const CanFrame& f) {
  RIMU_FUZZ_CHECK(f.length <= (f.fd ? CanFrame::kMaxFdData : CanFrame::kMaxClassicData), "length %u", f.length);
  RIMU_FUZZ_CHECK(!(f.error && f.remote), "error frame marked remote");
  RIMU_FUZZ_CHECK(!(f.error && f.extended), "error frame marked extended");
  RIMU_FUZZ_CHECK(f.id <= (f.extended || f.error ? 0x1FFFFFFFU : 0x7FFU), "id %x", f.id);
  RIMU_FUZZ_CHECK(f.fd_flags <= 0xF, "fd flags %x", f.fd_flags);
  if (f.remote) {
    for (std::size_t i = 0; i < CanFrame::kMaxFdData; ++i) RIMU_FUZZ_CHECK(f.data[i] == 0, "RTR with data");
  }
}

// Writer then parser: the same frame, time and interface.
void check_round_trip(const CandumpLine& line) {
  if (has_line_break(line.interface)) return;  // the writer refuses these, and says so
  const bool whole_us = line.time_ns % 1000 == 0;
  std::string text;
  rimu::replay::append_candump_line(
      text, line.time_ns, line.interface, line.frame,
      whole_us ? rimu::replay::CandumpTimestamp::microseconds : rimu::replay::CandumpTimestamp::nanoseconds);
  RIMU_FUZZ_CHECK(!text.empty() && text.back() == '\n', "line not terminated");
  text.pop_back();
  const CandumpLine again = rimu::replay::parse_candump_line(text);
  RIMU_FUZZ_CHECK(again.kind == CandumpLineKind::frame, "written line does not parse: '%s' (%s)", text.c_str(),
                  again.error ? again.error : "");
  RIMU_FUZZ_CHECK(again.time_ns == line.time_ns, "time %lld -> %lld", static_cast<long long>(line.time_ns),
                  static_cast<long long>(again.time_ns));
  RIMU_FUZZ_CHECK(again.interface == line.interface, "interface changed");
  RIMU_FUZZ_CHECK(again.frame == line.frame, "frame changed: '%s'", text.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // What each line is on its own, splitting on '\n' as the reader does.
  std::vector<CandumpLine> expected;
  std::uint64_t lines = 0;
  std::uint64_t invalid = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++lines;
    if (line.size() > CandumpReader::kMaxLineLength) {
      ++invalid;
      continue;
    }
    const CandumpLine parsed = rimu::replay::parse_candump_line(line);
    switch (parsed.kind) {
      case CandumpLineKind::frame:
        check_frame_shape(parsed.frame);
        RIMU_FUZZ_CHECK(!parsed.interface.empty(), "frame without interface");
        RIMU_FUZZ_CHECK(parsed.time_ns >= 0, "negative time");
        check_round_trip(parsed);
        expected.push_back(parsed);
        break;
      case CandumpLineKind::invalid:
        RIMU_FUZZ_CHECK(parsed.error != nullptr && parsed.error[0] != '\0', "invalid line without a reason");
        ++invalid;
        break;
      case CandumpLineKind::comment:
      case CandumpLineKind::dropcount:
      case CandumpLineKind::blank: break;
    }
  }

  std::istringstream in{std::string(text)};
  CandumpReader reader(in, "fuzz.log", kProblemsKept);
  CandumpRecord record;
  std::size_t frames = 0;
  std::uint64_t last_line = 0;
  while (reader.next(record)) {
    RIMU_FUZZ_CHECK(frames < expected.size(), "reader found more frames than lines hold");
    const CandumpLine& want = expected[frames];
    RIMU_FUZZ_CHECK(record.frame == want.frame && record.time_ns == want.time_ns && record.interface == want.interface,
                    "reader and line parser disagree on frame %zu", frames);
    RIMU_FUZZ_CHECK(record.line_number > last_line && record.line_number <= lines, "line number %llu",
                    static_cast<unsigned long long>(record.line_number));
    last_line = record.line_number;
    ++frames;
  }
  RIMU_FUZZ_CHECK(frames == expected.size(), "reader lost frames: %zu of %zu", frames, expected.size());

  const auto& c = reader.counts();
  RIMU_FUZZ_CHECK(c.lines == lines, "lines %llu, expected %llu", static_cast<unsigned long long>(c.lines),
                  static_cast<unsigned long long>(lines));
  RIMU_FUZZ_CHECK(c.frames + c.comments + c.dropcount_lines + c.blank + c.invalid == c.lines,
                  "line kinds do not add up");
  RIMU_FUZZ_CHECK(c.invalid == invalid, "invalid %llu, expected %llu", static_cast<unsigned long long>(c.invalid),
                  static_cast<unsigned long long>(invalid));
  RIMU_FUZZ_CHECK(reader.problems().size() == std::min<std::uint64_t>(c.invalid, kProblemsKept), "problems kept");
  std::uint64_t previous = 0;
  for (const auto& p : reader.problems()) {
    RIMU_FUZZ_CHECK(!p.reason.empty(), "problem without a reason");
    RIMU_FUZZ_CHECK(p.line_number > previous && p.line_number <= lines, "problem line number");
    RIMU_FUZZ_CHECK(p.text.size() <= rimu::replay::CandumpProblem::kMaxProblemText, "problem text too long");
    previous = p.line_number;
  }
  const std::string report = reader.problem_report();
  RIMU_FUZZ_CHECK((c.invalid == 0) == report.empty(), "report and invalid count disagree");

  // What an unreadable log is said to look like: any refused text gets a guess and a hint.
  std::vector<std::string_view> refused;
  for (const auto& p : reader.problems()) refused.emplace_back(p.text);
  const rimu::replay::LogFormatGuess guess = rimu::replay::guess_log_format(refused);
  RIMU_FUZZ_CHECK(guess.looks_like[0] != '\0' && guess.hint[0] != '\0', "a format guess without words");
  return 0;
}
