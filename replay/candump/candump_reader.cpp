#include "replay/candump/candump_reader.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace rimu::replay {
namespace {

constexpr std::size_t kBufferSize = std::size_t{64} * 1024;
constexpr const char* kOverlong = "line longer than 4096 characters";
constexpr const char* kCut =
    "the last line has no newline and is not a candump line: cut short (the recorder stopped by a "
    "crash or a power cut while writing it); not replayed";

}  // namespace

CandumpReader::CandumpReader(std::istream& in, std::string name, std::size_t problems_kept)
    : in_(&in), name_(std::move(name)), problems_kept_(problems_kept), buffer_(kBufferSize) {}

CandumpReader::CandumpReader(ReadSome read_some, std::string name, std::size_t problems_kept)
    : read_some_(std::move(read_some)), name_(std::move(name)), problems_kept_(problems_kept), buffer_(kBufferSize) {}

CandumpReader::CandumpReader(const std::string& path, std::size_t problems_kept)
    : owned_(std::make_unique<std::ifstream>(path, std::ios::binary)),
      in_(owned_.get()),
      name_(path),
      problems_kept_(problems_kept),
      buffer_(kBufferSize) {
  if (!*owned_) {
    throw std::runtime_error("cannot open candump log " + path + ": " + std::generic_category().message(errno));
  }
  // An ifstream opens a directory and then reads nothing, which would pass for an empty log.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw std::runtime_error("cannot open candump log " + path + ": it is a directory");
  }
}

CandumpReader::LineResult CandumpReader::read_line(std::string_view& line) {
  bool overlong = false;
  for (;;) {
    const char* start = buffer_.data() + begin_;
    const auto* newline = static_cast<const char*>(std::memchr(start, '\n', end_ - begin_));
    if (newline != nullptr) {
      const auto length = static_cast<std::size_t>(newline - start);
      begin_ += length + 1;
      if (overlong || length > kMaxLineLength) return LineResult::overlong;
      line = std::string_view(start, length);
      return LineResult::line;
    }
    if (eof_) {
      if (begin_ == end_) return overlong ? LineResult::overlong : LineResult::end;
      // A last line without '\n': other writers end a log so (can-utils reads it as a
      // line), and so does a log a crash or a power cut interrupted. It is replayed when it
      // parses; a cut in the data reads as a shorter frame, which no node's frame is.
      line = std::string_view(start, end_ - begin_);
      begin_ = end_;
      return overlong ? LineResult::overlong : LineResult::unterminated;
    }
    // Move the partial line to the front and read more behind it.
    if (begin_ != 0) {
      std::memmove(buffer_.data(), start, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (end_ > kMaxLineLength) {
      overlong = true;
      end_ = 0;  // drop what we have; keep dropping up to the next '\n'
    }
    const std::size_t got = read_more(buffer_.data() + end_, buffer_.size() - end_);
    end_ += got;
    if (got == 0) eof_ = true;
  }
}

std::size_t CandumpReader::read_more(char* buffer, std::size_t capacity) {
  if (read_some_) return read_some_(buffer, capacity);
  in_->read(buffer, static_cast<std::streamsize>(capacity));
  return static_cast<std::size_t>(in_->gcount());
}

bool CandumpReader::next(CandumpRecord& out) {
  for (;;) {
    std::string_view text;
    const LineResult result = read_line(text);
    if (result == LineResult::end) return false;
    ++counts_.lines;
    if (result == LineResult::overlong) {
      ++counts_.invalid;
      if (problems_.size() < problems_kept_) {
        problems_.push_back(CandumpProblem{counts_.lines, kOverlong, {}});
      }
      continue;
    }
    const CandumpLine line = parse_candump_line(text);
    if (result == LineResult::unterminated && line.kind == CandumpLineKind::invalid) {
      note_problem(text, kCut);
      continue;
    }
    switch (line.kind) {
      case CandumpLineKind::frame:
        ++counts_.frames;
        out.line_number = counts_.lines;
        out.time_ns = line.time_ns;
        out.interface = line.interface;
        out.frame = line.frame;
        return true;
      case CandumpLineKind::comment: ++counts_.comments; break;
      case CandumpLineKind::dropcount:
        ++counts_.dropcount_lines;
        counts_.dropped_frames += line.dropped_frames;
        break;
      case CandumpLineKind::blank: ++counts_.blank; break;
      case CandumpLineKind::invalid: note_problem(text, line.error); break;
    }
  }
}

void CandumpReader::note_problem(std::string_view line, const char* reason) {
  ++counts_.invalid;
  if (problems_.size() >= problems_kept_) return;
  problems_.push_back(
      CandumpProblem{counts_.lines, reason, std::string(line.substr(0, CandumpProblem::kMaxProblemText))});
}

std::string CandumpReader::problem_report() const { return problem_report(name_, problems_, counts_.invalid); }

std::string CandumpReader::problem_report(const std::string& name, const std::vector<CandumpProblem>& problems,
                                          std::uint64_t invalid) {
  std::string out;
  for (const CandumpProblem& p : problems) {
    out += name + ":" + std::to_string(p.line_number) + ": " + p.reason + ": " + p.text + "\n";
  }
  if (invalid > problems.size()) {
    out += name + ": " + std::to_string(invalid - problems.size()) + " more invalid lines not listed\n";
  }
  return out;
}

}  // namespace rimu::replay
