#pragma once
// EpochAligner: samples from free-running node clocks in, epochs on a common host-time grid
// out. Each node's value is interpolated to the epoch instant through its samples around it
// (a cubic through three at or before it and the one after, or linearly between the two
// that bracket it), by estimated sampling instant (NodeClock), with the uncertainty the
// alignment adds (interpolation.hpp, NodeClock::timing_sigma_ns). An epoch waits at most
// the latency budget for late nodes; it goes out earlier when every node is in.
//
// Pure and deterministic: time is an argument (replay passes a log's own receive timestamps
// as "now"), nothing reads a clock, and after construction nothing allocates.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "drivers/alignment/aligned_epoch.hpp"
#include "drivers/alignment/aligner_config.hpp"
#include "drivers/alignment/interpolation.hpp"
#include "drivers/alignment/node_clock.hpp"
#include "drivers/alignment/node_sequencer.hpp"
#include "drivers/alignment/sample_history.hpp"
#include "drivers/node_sample.hpp"

namespace rimu::drivers::alignment {

enum class PushOutcome : std::uint8_t {
  kAccepted,
  kRestarted,    // accepted as the first sample of a rebooted node's new timeline
  kDuplicate,    // dropped, counted
  kOutOfOrder,   // dropped, counted
  kUnknownNode,  // node number outside 1..node_count: dropped, counted
};

class EpochAligner {
 public:
  // Throws find_config_error()'s ConfigurationError (a std::invalid_argument) on a bad config.
  explicit EpochAligner(const AlignerConfig& config = {});

  PushOutcome push(const NodeSample& sample);

  // Emits, oldest first, every epoch whose deadline (epoch time + latency budget) is at or
  // before now_host_ns, or which is at or before now_host_ns and for which every node already
  // has a sample at or after it. on_epoch(const AlignedEpoch&) is called once per epoch; the
  // reference is valid only during the call. Returns the number emitted.
  template <class OnEpoch>
  std::size_t poll(std::int64_t now_host_ns, OnEpoch&& on_epoch) {
    std::size_t emitted = 0;
    while (prepare_next_epoch(now_host_ns)) {
      on_epoch(static_cast<const AlignedEpoch&>(epoch_));
      ++emitted;
    }
    return emitted;
  }

  const AlignerConfig& config() const { return config_; }
  std::int64_t epoch_period_ns() const { return epoch_period_ns_; }
  // node is 1-based, 1..node_count.
  NodeAlignmentStats node_stats(int node) const;
  const NodeClock& clock(int node) const { return tracks_[index_of(node)].clock; }
  const AlignerStats& stats() const { return stats_; }
  bool started() const { return started_; }
  std::int64_t next_epoch_index() const { return next_index_; }
  // When the next epoch is due at the latest (its time + the latency budget, saturated at
  // the end of int64 time); nullopt before the first sample and once the grid has run past
  // that end (year 2262), where no epoch can be emitted any more.
  std::optional<std::int64_t> next_deadline_ns() const;

 private:
  struct NodeTrack {
    explicit NodeTrack(const AlignerConfig& c) : sequencer(1e6 / c.sample_rate_hz), clock(clock_config_for(c)) {}
    NodeSequencer sequencer;
    NodeClock clock;
    SampleHistory history;
    NodeAlignmentStats stats;
    std::uint64_t cursor = 0;  // first history position whose instant is after the last epoch
    std::int64_t newest_instant_ns = 0;
  };

  static std::size_t index_of(int node) { return static_cast<std::size_t>(node - 1); }
  // A node whose samples keep arriving later than its clock model says (their path got slower
  // after an outage, a reconnect through a buffering adapter) by more than the epochs can wait
  // misses every epoch: the model starts again at that point instead of leaving the node stale
  // until the old, faster arrivals leave the fit window (32 s).
  static NodeClockConfig clock_config_for(const AlignerConfig& c) {
    NodeClockConfig clock = c.clock;
    const auto period_ns = static_cast<std::int64_t>(1e9 / c.sample_rate_hz);
    const std::int64_t can_wait_ns = std::max<std::int64_t>(c.latency_budget_ns, c.stale_after_periods * period_ns);
    clock.step_forward_ns =
        std::min(clock.step_forward_ns, std::max<std::int64_t>(can_wait_ns, kMinClockStepForward_ns));
    return clock;
  }
  // Below this a burst of bus congestion would restart clock models that are right.
  static constexpr std::int64_t kMinClockStepForward_ns = 20'000'000;
  bool prepare_next_epoch(std::int64_t now_host_ns);
  // nullopt when index * period is outside int64.
  std::optional<std::int64_t> epoch_time_ns(std::int64_t index) const;
  bool all_nodes_in(std::int64_t epoch_ns) const;
  NodeEpoch align_node(NodeTrack& track, std::int64_t epoch_ns);
  // The value, noise gain and alignment uncertainty of a node whose samples at `right` - 1 and
  // `right` bracket the epoch, both with values.
  void interpolate_node(const NodeTrack& track, std::uint64_t right, std::int64_t epoch_ns, NodeEpoch& out) const;
  void accept(NodeTrack& track, const NodeSample& sample, const Arrival& arrival);

  AlignerConfig config_;
  std::int64_t epoch_period_ns_;
  std::int64_t stale_window_ns_;
  double sample_period_s_;
  std::vector<NodeTrack> tracks_;  // sized once, in the constructor
  AlignerStats stats_;
  bool started_ = false;
  std::int64_t next_index_ = 0;
  // The first of the consecutive polls whose "now" was behind the grid by more than the
  // backlog (a host clock step back, or an old frame's time), none since the last current one.
  std::optional<std::int64_t> behind_since_ns_;
  AlignedEpoch epoch_;
};

}  // namespace rimu::drivers::alignment
