#pragma once
// The text form of one aligned epoch, as rimu-align prints it:
//
//   1700000000.010000000 9.806650 - 9.810002 ... FMFFSFI
//
// host time in seconds (9 decimals), each node's specific force in m/s^2 (6 decimals, the
// wire's resolution) or '-' when the epoch has no value for it, then one letter per node:
// F fresh, M missing, S stale, I invalid.

#include <string>

#include "drivers/alignment/aligned_epoch.hpp"

namespace rimu::align {

char state_letter(drivers::alignment::NodeEpochState state);

// Appends the line, '\n' included.
void append_epoch_line(std::string& out, const drivers::alignment::AlignedEpoch& epoch);

// The comment line that heads the stream, '\n' included.
std::string epoch_stream_header(int node_count);

}  // namespace rimu::align
