#pragma once
// The health state a correct daemon ends each node in, derived while the samples are made
// (docs/sim.md, "Expected health"): from what each node really sent, not from what the
// scenario meant to do, so overlapping faults, drops and reboots are accounted for as they
// happened.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/sim/scenario.hpp"

namespace rimu::sim {

enum class ExpectedState : std::uint8_t { ok, faulty, stale, invalid };
enum class ExpectedReason : std::uint8_t {
  none,
  parity,     // a deviation of >= detectable_sigmas for >= min_detect_s, isolable
  flat_line,  // identical values for >= 2 flat_line_epochs: stuck
  no_data,    // nothing received for >= stale_after_s at the end of the log
  // The last sample was not valid; the names and their precedence are the fdi health
  // engine's (HealthReason), so a regression test can compare them as they are.
  no_measurement,  // INT32_MIN
  node_self_test_failed,
  node_saturated,
  node_over_temperature,
};
std::string_view to_string(ExpectedState s);
std::string_view to_string(ExpectedReason r);

struct NodeExpectation {
  ExpectedState state = ExpectedState::ok;
  ExpectedReason reason = ExpectedReason::none;
  std::optional<double> detectable_by_s;  // when the faulty criterion was met
  // The outcome is close to a criterion's edge: a correct daemon may end in another state.
  // `note` says which edge. Regression tests skip marginal nodes.
  bool marginal = false;
  std::string note;
  double max_deviation_sigmas = 0.0;  // over samples the daemon could use
  std::uint64_t longest_flat_run = 0;
};

struct SampleObservation {
  double time_s = 0.0;
  bool transmitted = false;  // the node sent it (not in a dropout)
  bool delivered = false;    // and the host received it
  bool has_value = false;
  std::uint8_t status = 0;
  std::int32_t raw = 0;
  double deviation_sigmas = 0.0;
  std::int64_t receive_ns = 0;  // since t = 0; when delivered
};

class ExpectedHealth {
 public:
  ExpectedHealth(int node_count, const TruthCriteria& criteria);

  // Observations of one node come in time order; nodes interleave roughly in time (the
  // simulation merges them by receive time), which the isolability check relies on.
  void observe(int node_index, const SampleObservation& o);
  // Settles every node's state as of the log's last line.
  void finish(std::int64_t end_of_log_ns);

  const NodeExpectation& node(int node_index) const { return nodes_[static_cast<std::size_t>(node_index)].result; }
  int node_count() const { return static_cast<int>(nodes_.size()); }

 private:
  struct NodeTrack {
    NodeExpectation result;
    bool latched = false;
    std::optional<double> run_start_s;   // of the current run of detectable deviation
    std::optional<double> last_valid_s;  // last sample the daemon could use
    double current_deviation_sigmas = 0.0;
    bool has_valid_raw = false;
    std::int32_t last_valid_raw = 0;
    std::uint64_t flat_run = 0;
    bool ever_delivered = false;
    std::int64_t last_delivered_ns = 0;
    bool last_delivered_has_value = true;
    std::uint8_t last_delivered_status = 0;
    std::string isolation_note;
  };

  void latch(NodeTrack& n, double t_s, ExpectedReason reason);
  bool isolable(double t_s, std::string& why) const;

  TruthCriteria criteria_;
  std::vector<NodeTrack> nodes_;
};

}  // namespace rimu::sim
