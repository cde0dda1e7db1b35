// Splits a client's byte stream into request lines without ever holding more than one
// line's worth (max_line_bytes) of it: the memory bound of docs/protocol.md, "Limits".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rimu::daemon {

class RequestLineAssembler {
 public:
  enum class Outcome {
    more,       // all bytes consumed; maybe a partial line is held
    stopped,    // on_line asked to stop; the rest of the chunk was dropped
    oversized,  // a line passed max_line_bytes; the stream can no longer be framed
  };

  explicit RequestLineAssembler(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {
    partial_.reserve(max_line_bytes_);
  }

  // Calls on_line(std::string_view line) (newline removed) for each complete line in
  // `bytes`; on_line returns false to stop (e.g. the client was closed meanwhile).
  template <typename OnLine>
  Outcome feed(std::string_view bytes, OnLine&& on_line) {
    while (!bytes.empty()) {
      const auto newline = bytes.find('\n');
      const std::string_view segment = bytes.substr(0, newline);
      if (partial_.size() + segment.size() > max_line_bytes_) {
        partial_.clear();
        return Outcome::oversized;
      }
      if (newline == std::string_view::npos) {
        partial_.append(segment);
        return Outcome::more;
      }
      bytes.remove_prefix(newline + 1);
      bool go_on;
      if (partial_.empty()) {
        go_on = on_line(segment);  // the common case: a whole line in one read, no copy
      } else {
        partial_.append(segment);
        go_on = on_line(std::string_view(partial_));
        partial_.clear();
      }
      if (!go_on) return Outcome::stopped;
    }
    return Outcome::more;
  }

  bool has_partial_line() const { return !partial_.empty(); }
  std::size_t max_line_bytes() const { return max_line_bytes_; }

 private:
  std::size_t max_line_bytes_;
  std::string partial_;
};

}  // namespace rimu::daemon
