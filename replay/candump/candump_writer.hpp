#pragma once
// Writes frames as candump -l does, so that canplayer -I, log2asc and our reader take them.

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

#include "replay/candump/candump_line.hpp"

namespace rimu::replay {

class CandumpWriter {
 public:
  explicit CandumpWriter(std::ostream& out, CandumpTimestamp digits = CandumpTimestamp::microseconds)
      : out_(&out), digits_(digits) {}

  // One frame line. Throws std::invalid_argument for an unusable interface name.
  void write(std::int64_t time_ns, std::string_view interface, const CanFrame& frame);
  // candump's own drop report line, as it writes it when SO_RXQ_OVFL counts losses.
  void write_dropcount(std::uint32_t dropped, std::string_view interface, std::uint32_t total);

  std::uint64_t frames_written() const { return frames_; }

 private:
  std::ostream* out_;
  CandumpTimestamp digits_;
  std::string line_;
  std::uint64_t frames_ = 0;
};

}  // namespace rimu::replay
