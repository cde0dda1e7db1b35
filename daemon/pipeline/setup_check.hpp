#pragma once
// The configuration checked against what the bus carries (issue 18 item 3): a wrong setup
// otherwise replays as "0 epochs" or every node stale without a word. Watches every frame
// (fixed per-identifier counters, no allocation) and the parity of the first seconds, and
// once a second of frame time judges:
//   - frames on identifiers no node has that are laid out like a node's (DLC 8, the 4-bit
//     counter +1 per frame, the reserved bit clear): a block of them suggests can.base_id
//     (and imu.node_count), one right after the configured nodes suggests imu.node_count;
//   - each configured node's rate, measured from its own timestamps between consecutive
//     frames, against imu.sample_rate_hz;
//   - configured nodes never heard after a grace time (the last ones: imu.node_count);
//   - the whitened parity of the first seconds against chi-square's mean (noise.sigma_mps2);
// and carries the unit hints of the configuration (config/unit_hints.hpp). Pure: time comes
// with the frames, as in the Pipeline. docs/daemon.md, "Setup check", says what each warning
// means and when it is raised.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "daemon/config/daemon_config.hpp"
#include "drivers/can_frame.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/parity_matrix.hpp"

namespace rimu::daemon {

// The `code` of a warning (schema/enums.schema.json, setup_warning_code).
enum class SetupCode : std::uint8_t {
  config_unit,           // a setting that loads but looks typed in the wrong unit
  unknown_node_ids,      // node-like frames on identifiers no configured node has
  node_not_configured,   // node-like frames right after the configured nodes' identifiers
  node_never_heard,      // a configured node sent nothing within the grace time
  sample_rate_mismatch,  // the nodes' measured rate is not imu.sample_rate_hz
  parity_too_large,      // healthy-looking parity far above chi-square for the configured sigma
  parity_too_small,      // ... far below it: the configured sigma hides faults
};
const char* to_string(SetupCode code);

struct SetupWarning {
  SetupCode code = SetupCode::config_unit;
  std::string subject;        // what it is about within its code (not emitted; identifies it)
  std::string message;        // one line for a person, with the fix when there is one
  std::string key;            // the configuration key to change; empty when none
  std::string suggestion;     // the value to give it; empty when there is no guess
  std::vector<int> nodes;     // node numbers concerned (for nodes not configured: the numbers they would have)
  std::int64_t since_ns = 0;  // frame time it was first raised; 0: at configuration load
};

// What was seen on one 11-bit identifier: its classic DLC-8 data frames.
struct IdTraffic {
  std::uint64_t frames = 0;
  std::uint64_t in_sequence = 0;  // frames whose counter followed the previous one's, reserved bit clear
  std::uint64_t timed_pairs = 0;  // of those, with a plausible node-time step (0 < dt < 1 s)
  std::uint64_t timed_us = 0;     // the sum of those steps
  std::uint32_t last_time_us = 0;
  std::uint8_t last_counter = 0;
};

class SetupCheck {
 public:
  static constexpr std::int64_t kInterval_ns = 1'000'000'000;
  // From the first frame: node-like frames and rates are judged after kSettle_ns, silent
  // nodes after kGrace_ns (a node may boot a few seconds after the bus is up).
  static constexpr std::int64_t kSettle_ns = 2'000'000'000;
  static constexpr std::int64_t kGrace_ns = 5'000'000'000;
  static constexpr std::uint64_t kMinFrames = 100;      // per identifier, before it looks like a node
  static constexpr double kMinInSequence = 0.9;         // fraction of frames in counter sequence
  static constexpr std::uint64_t kMinTimedPairs = 100;  // before a rate is measured
  static constexpr double kRateTolerance = 0.05;        // |measured / configured - 1| beyond this is a mismatch
  // Parity: of all the configured nodes, not the engine's (after false isolations, which a
  // sigma too small causes within 100 ms, the engine's parity is of the sensors left, a
  // subset picked for their small residuals); over the first kParityWindow_ns of epochs
  // with every node fresh (at least kMinParityEpochs, at most kMaxParityEpochs); the median,
  // not the mean, so that a fault that starts in the second half of the window does not pass
  // for noise (the sample log's bias at 4 s); a median whitened FD over dof beyond these factors
  // (sigma off by 2) is no chance: the mean of 100 chi-square(1) draws is above 1.5 once in 10^4.
  static constexpr std::int64_t kParityWindow_ns = 3'000'000'000;
  static constexpr std::uint64_t kMinParityEpochs = 100;
  static constexpr std::size_t kMaxParityEpochs = 4096;  // 3 s at 1 kHz fit
  // The aligner's interpolant weighs the node's samples around the epoch, and the reading's
  // noise variance is the sum of the squared weights times sigma^2. Over a phase spread evenly
  // (free-running clocks) that averages 2/3 for linear interpolation (between 1/2 and 1) and
  // 0.998 for the cubic through three samples before and one after (between 0.748 and 1.178;
  // docs/alignment.md, "Interpolants"). The measured ratio is divided by it so that the sigma
  // suggested is the sensor's own, noise.sigma_mps2's meaning.
  static constexpr double kLinearVarianceFactor = 2.0 / 3.0;
  static constexpr double kCubicVarianceFactor = 0.998;
  static double interpolation_variance_factor(drivers::alignment::Interpolant interpolant) {
    return interpolant == drivers::alignment::Interpolant::kLinear ? kLinearVarianceFactor : kCubicVarianceFactor;
  }
  static constexpr double kParityTooLarge = 4.0;
  static constexpr double kParityTooSmall = 0.25;

  explicit SetupCheck(const DaemonConfig& config);

  // A reload changed what the engine reads (sigmas, geometry): the hints and the parity's
  // sigma follow; the next evaluate() says what changed.
  void apply_reload(const DaemonConfig& config);

  // Every received frame, before it is decoded.
  void observe_frame(const drivers::ReceivedFrame& frame);
  // Every epoch's readings, as the health engine gets them: while the parity window is open,
  // the whitened parity of the epochs in which every node is fresh.
  void observe_readings(std::span<const fdi::SensorReading> readings, std::int64_t time_ns);

  bool due(std::int64_t now_ns) const { return first_frame_ns_ != 0 && now_ns >= next_check_ns_; }
  // Judges every check at now_ns; returns how many warnings were raised for the first time
  // (the last ones of warnings()). Allocates: once a second, never per frame.
  std::size_t evaluate(std::int64_t now_ns);

  const std::vector<SetupWarning>& warnings() const { return warnings_; }
  // Changes whenever a warning is raised or cleared (not when only its counts change).
  std::uint64_t revision() const { return revision_; }

  const IdTraffic& traffic(std::uint32_t can_id) const { return traffic_.at(can_id); }
  bool looks_like_node(std::uint32_t can_id) const;
  // Frames per second from the identifier's own node timestamps; nullopt until measured.
  std::optional<double> measured_rate_hz(std::uint32_t can_id) const;
  bool is_configured(std::uint32_t can_id) const { return node_of_id_.at(can_id) != 0; }
  // Parity: epochs counted; once the window is closed, the median whitened FD over chi-square's
  // median, and that over interpolation_variance_factor(): the sensors' (sigma_true / sigma_configured)^2.
  std::uint64_t parity_epochs() const { return parity_fd_.size(); }
  std::optional<double> parity_median_ratio() const;
  std::optional<double> sigma_ratio_squared() const;
  std::int64_t first_frame_ns() const { return first_frame_ns_; }

 private:
  void take_hints();
  void take_noise();
  void close_parity_window();
  void judge_unknown_ids(std::vector<SetupWarning>& out) const;
  void judge_rates(std::vector<SetupWarning>& out) const;
  void judge_silent_nodes(std::int64_t now_ns, std::vector<SetupWarning>& out) const;
  void judge_parity(std::vector<SetupWarning>& out) const;
  SetupWarning node_block_warning(std::uint32_t first, std::uint32_t last) const;

  DaemonConfig config_;
  double reference_sigma_mps2_ = 0.0;
  fdi::SensorVector whitening_;              // sigma_ref / sigma_k
  std::optional<fdi::ParityMatrix> parity_;  // of the whitened axes; none for a geometry FDI refuses
  bool default_ids_ = true;                  // every node at base + k
  std::array<std::uint8_t, drivers::NodeIdMap::kMaxStandardId + 1> node_of_id_{};  // 0: no node
  std::vector<IdTraffic> traffic_;  // by identifier, sized once (100 kB: not on the stack)
  std::vector<SetupWarning> config_hints_;
  std::vector<SetupWarning> warnings_;
  std::uint64_t revision_ = 0;
  std::int64_t first_frame_ns_ = 0;
  std::int64_t next_check_ns_ = 0;
  std::int64_t parity_first_ns_ = 0;
  std::vector<double> parity_fd_;  // whitened FD per epoch, capacity kMaxParityEpochs reserved once
  double parity_median_ratio_ = 0.0;
  int parity_dof_ = 0;
  bool parity_closed_ = false;  // the window is over: the verdict stands
};

}  // namespace rimu::daemon
