#include "tools/align/epoch_line.hpp"

#include <cinttypes>
#include <cstdio>

namespace rimu::align {

using drivers::alignment::AlignedEpoch;
using drivers::alignment::NodeEpochState;

char state_letter(NodeEpochState state) {
  switch (state) {
    case NodeEpochState::kFresh: return 'F';
    case NodeEpochState::kMissing: return 'M';
    case NodeEpochState::kStale: return 'S';
    case NodeEpochState::kInvalid: return 'I';
  }
  return '?';
}

void append_epoch_line(std::string& out, const AlignedEpoch& epoch) {
  char buf[64];
  std::int64_t seconds = epoch.host_time_ns / 1'000'000'000;
  std::int64_t nanos = epoch.host_time_ns % 1'000'000'000;
  if (nanos < 0) {
    nanos += 1'000'000'000;
    --seconds;
  }
  std::snprintf(buf, sizeof buf, "%" PRId64 ".%09" PRId64, seconds, nanos);
  out += buf;
  for (int k = 0; k < epoch.node_count; ++k) {
    const auto& node = epoch.nodes[static_cast<std::size_t>(k)];
    if (node.has_value) {
      std::snprintf(buf, sizeof buf, " %.6f", node.specific_force_mps2);
      out += buf;
    } else {
      out += " -";
    }
  }
  out += ' ';
  for (int k = 0; k < epoch.node_count; ++k) out += state_letter(epoch.nodes[static_cast<std::size_t>(k)].state);
  out += '\n';
}

std::string epoch_stream_header(int node_count) {
  return "# rimu-align: host time (s), specific force of nodes 1.." + std::to_string(node_count) +
         " (m/s^2, '-' = no value), states (F fresh, M missing, S stale, I invalid)\n";
}

}  // namespace rimu::align
