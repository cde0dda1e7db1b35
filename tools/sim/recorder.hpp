#pragma once
// Writes a simulation's frames in the formats a host would record or receive them: a candump
// log (the project's CandumpWriter) and the byte stream a Lawicel (slcan) adapter sends
// (the project's slcan encoder).

#include <cstdint>
#include <ostream>

#include "replay/candump/candump_writer.hpp"
#include "tools/sim/simulation.hpp"

namespace rimu::sim {

struct RecorderSinks {
  replay::CandumpWriter* candump = nullptr;  // with the scenario's interface name
  std::ostream* slcan = nullptr;
  // Append the adapter's 4-digit millisecond timestamp, counted from t = 0 modulo 60000
  // (the adapter's timer started with the scenario).
  bool slcan_timestamps = false;
};

struct RecorderTotals {
  std::uint64_t candump_lines = 0;
  std::uint64_t slcan_frames = 0;
  std::uint64_t slcan_skipped = 0;  // error and CAN FD frames: an slcan adapter does not pass them on
};

// Runs the simulation to its end through the sinks.
RecorderTotals record(Simulation& simulation, const RecorderSinks& sinks);

}  // namespace rimu::sim
