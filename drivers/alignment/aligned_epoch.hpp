#pragma once
// What the EpochAligner hands on: one epoch on the common host-time grid, each node's value
// interpolated to the epoch instant or marked missing/stale/invalid with the reason, and the
// per-node counters and clock estimates the daemon's STATS reads.

#include <array>
#include <cstdint>

#include "drivers/node_sample.hpp"

namespace rimu::drivers::alignment {

enum class NodeEpochState : std::uint8_t {
  kFresh,    // value interpolated between two consecutive valid samples
  kMissing,  // the node is alive but gave no usable bracket (lost samples, or late past the budget)
  kStale,    // no sample from the node within the stale window before the epoch
  kInvalid,  // the bracketing samples carry no value or a status flag: not the node's fault to blame
};

// Bits 0-2 are the node's own status bits (NodeStatusFlag) from the bracketing samples.
enum NodeEpochFlag : std::uint8_t {
  kEpochSaturated = kNodeSaturated,
  kEpochSelfTestFailed = kNodeSelfTestFailed,
  kEpochOverTemperature = kNodeOverTemperature,
  kEpochNoValue = 1U << 3,      // a bracketing sample had no valid measurement (INT32_MIN)
  kEpochLate = 1U << 4,         // missing: the next sample had not arrived by the deadline
  kEpochLostSamples = 1U << 5,  // missing: samples were lost between the bracketing ones
  // The node's clock model is younger than its settle time; also on a stale epoch of a node whose
  // samples are in but not yet fitted (start-up: settling, not silent).
  kEpochClockSettling = 1U << 6,
};

inline constexpr std::uint8_t kEpochStatusFlags = kEpochSaturated | kEpochSelfTestFailed | kEpochOverTemperature;

struct NodeEpoch {
  NodeEpochState state = NodeEpochState::kStale;
  std::uint8_t flags = 0;  // NodeEpochFlag bits
  bool has_value = false;
  double specific_force_mps2 = 0.0;  // meaningful only when has_value
  // Standard uncertainty (1 sigma) that the alignment itself adds to specific_force_mps2: the
  // clock model's timing uncertainty times the signal's local slope, and the interpolation
  // error from its local curvature and the sample spacing (docs/alignment.md, "Alignment
  // uncertainty"). The node's own noise is not in it; 0 where it is not estimated (a value
  // taken as is, with no sample after it). Meaningful only when has_value.
  double alignment_sigma_mps2 = 0.0;
  // sqrt(sum of squared interpolation weights): the node's white noise reaches
  // specific_force_mps2 multiplied by this (linear: 0.71-1, cubic: 1-1.085).
  double noise_gain = 1.0;
};

struct AlignedEpoch {
  std::int64_t index = 0;         // host_time_ns = index * epoch period
  std::int64_t host_time_ns = 0;  // CLOCK_REALTIME
  int node_count = 0;
  std::array<NodeEpoch, kMaxNodes> nodes{};  // nodes[k - 1] is node k; the first node_count are used
};

struct NodeAlignmentStats {
  // Arrivals
  std::uint64_t samples = 0;           // accepted in-order samples
  std::uint64_t lost = 0;              // from counter and timestamp gaps, less late ones that showed up
  std::uint64_t duplicates = 0;        // dropped: already seen
  std::uint64_t out_of_order = 0;      // dropped: older than the newest accepted sample
  std::uint64_t reboots = 0;           // node clock restarts
  std::uint64_t sequence_errors = 0;   // counter and timestamp disagreed
  std::uint64_t invalid_samples = 0;   // has_value == false
  std::uint64_t flagged_samples = 0;   // any status flag set
  std::uint64_t clock_steps = 0;       // clock model reset on a host or node clock step
  std::uint64_t history_overruns = 0;  // samples pushed out of the history before use (poll too rare)
  // Epochs
  std::uint64_t late = 0;  // epochs missed because the sample came after the deadline
  std::uint64_t fresh_epochs = 0;
  std::uint64_t missing_epochs = 0;
  std::uint64_t stale_epochs = 0;
  std::uint64_t invalid_epochs = 0;
  // Clock estimate (at the newest sample)
  bool clock_valid = false;
  bool clock_settled = false;
  std::int64_t clock_offset_ns = 0;  // host time - node time, ns
  double clock_drift_ppm = 0.0;      // positive: the node clock runs fast
};

struct AlignerStats {
  std::uint64_t epochs = 0;                // emitted
  std::uint64_t epochs_skipped = 0;        // backlog past max_backlog_ns, not emitted
  std::uint64_t grid_resyncs = 0;          // the host clock went back past the grid
  std::uint64_t unknown_node_samples = 0;  // node number outside 1..node_count
};

}  // namespace rimu::drivers::alignment
