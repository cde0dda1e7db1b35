#pragma once
// A candump log through the transport's decoder and the EpochAligner, as replay does it:
// each frame's own receive timestamp is "now", so the output depends on the log alone.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "drivers/alignment/epoch_aligner.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "replay/candump/candump_reader.hpp"

namespace rimu::align {

struct LogAlignmentOptions {
  drivers::alignment::AlignerConfig aligner{};
  std::uint32_t id_base = drivers::NodeIdMap::kDefaultBase;
  std::optional<std::string> interface;  // only frames from this interface, when given
};

struct LogAlignmentResult {
  std::uint64_t epochs = 0;
  std::uint64_t frames_other_interfaces = 0;
  std::uint64_t frames_out_of_time_order = 0;  // receive time earlier than the previous frame's
  drivers::FrameCounts frames;
};

// Writes the header and one line per epoch to `out`; at the end of the log, emits what the
// last frame's time plus the latency budget makes due. Throws std::invalid_argument for an
// unusable configuration (the message names the key) or id map.
class LogAlignment {
 public:
  explicit LogAlignment(const LogAlignmentOptions& options);

  LogAlignmentResult run(replay::CandumpReader& reader, std::ostream& out);

  const drivers::alignment::EpochAligner& aligner() const { return aligner_; }
  // Per-node counters and clock estimates, one line per node, for stderr.
  std::string summary() const;

 private:
  LogAlignmentOptions options_;
  drivers::SampleDecoder decoder_;
  drivers::alignment::EpochAligner aligner_;
};

}  // namespace rimu::align
