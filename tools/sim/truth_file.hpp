#pragma once
// The truth file (--truth): what was simulated and what a correct daemon ends in, as JSON.
// Its format is documented field by field in docs/sim.md ("Truth file").

#include <cstdint>
#include <optional>

#include <nlohmann/json.hpp>

#include "tools/sim/simulation.hpp"

namespace rimu::sim {

inline constexpr const char* kTruthFormat = "rimu-sim-truth";
inline constexpr int kTruthVersion = 1;

struct OutputTotals {
  std::optional<std::uint64_t> slcan_frames;   // written to --slcan (classic frames only)
  std::optional<std::uint64_t> slcan_skipped;  // error and CAN FD frames slcan cannot carry
};

// From a simulation that has run to its end (Simulation::finished()).
nlohmann::ordered_json build_truth(const Simulation& simulation, const OutputTotals& outputs = {});

}  // namespace rimu::sim
