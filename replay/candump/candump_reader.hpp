#pragma once
// Reads a candump log one line at a time, in constant memory: frames come out with their
// timestamps and interface names; comments, DROPCOUNT and blank lines are skipped and
// counted; lines that are none of these are counted and reported with their line number
// and the reason, and reading goes on. A last line without its newline is read like
// any other when it parses (can-utils' own reading; other writers end logs so); when it
// does not (a log cut by a crash or a power cut) it is reported as cut short and every
// whole line before it is replayed.

#include <cstdint>
#include <fstream>
#include <functional>
#include <istream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "replay/candump/candump_line.hpp"

namespace rimu::replay {

struct CandumpRecord {
  std::uint64_t line_number = 0;  // 1-based
  std::int64_t time_ns = 0;
  std::string_view interface;  // valid until the next call to next()
  CanFrame frame;
};

struct CandumpProblem {
  std::uint64_t line_number = 0;
  std::string reason;
  std::string text;  // the line, cut to kMaxProblemText characters

  static constexpr std::size_t kMaxProblemText = 120;
};

struct CandumpReadCounts {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t comments = 0;
  std::uint64_t dropcount_lines = 0;
  std::uint64_t dropped_frames = 0;  // the sum of what DROPCOUNT lines said candump lost
  std::uint64_t blank = 0;
  std::uint64_t invalid = 0;

  friend bool operator==(const CandumpReadCounts&, const CandumpReadCounts&) = default;
};

class CandumpReader {
 public:
  static constexpr std::size_t kMaxLineLength = 4096;  // a 64-byte FD line is ~170
  static constexpr std::size_t kDefaultProblemsKept = 100;

  // Reads from a stream the caller keeps alive. `name` is used in problem reports.
  explicit CandumpReader(std::istream& in, std::string name = "<stream>",
                         std::size_t problems_kept = kDefaultProblemsKept);
  // Opens a file; throws std::runtime_error naming it when it cannot be opened.
  explicit CandumpReader(const std::string& path, std::size_t problems_kept = kDefaultProblemsKept);
  // Reads what read_some gives: up to `capacity` bytes into `buffer`, at least one, or 0 at the
  // end of the input. For a pipe, whose reader must not wait for a whole buffer to fill
  // (rimud's LogFeed); std::istream::read would.
  using ReadSome = std::function<std::size_t(char* buffer, std::size_t capacity)>;
  CandumpReader(ReadSome read_some, std::string name, std::size_t problems_kept = kDefaultProblemsKept);

  // The next frame; false at the end of the input.
  bool next(CandumpRecord& out);

  const CandumpReadCounts& counts() const { return counts_; }
  // The first problems_kept invalid lines; counts().invalid has them all.
  const std::vector<CandumpProblem>& problems() const { return problems_; }
  // "log.txt:12: timestamp needs 6 or 9 decimals: (1.5) can0 101#00", one per line.
  std::string problem_report() const;
  static std::string problem_report(const std::string& name, const std::vector<CandumpProblem>& problems,
                                    std::uint64_t invalid);
  const std::string& name() const { return name_; }

 private:
  enum class LineResult : std::uint8_t { line, overlong, unterminated, end };
  LineResult read_line(std::string_view& line);
  void note_problem(std::string_view line, const char* reason);
  std::size_t read_more(char* buffer, std::size_t capacity);

  std::unique_ptr<std::ifstream> owned_;
  std::istream* in_ = nullptr;
  ReadSome read_some_;
  std::string name_;
  std::size_t problems_kept_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  // unread bytes are buffer_[begin_, end_)
  std::size_t end_ = 0;
  bool eof_ = false;
  CandumpReadCounts counts_;
  std::vector<CandumpProblem> problems_;
};

}  // namespace rimu::replay
