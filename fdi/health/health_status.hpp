#pragma once
// What the online health engine knows after an epoch: per-sensor health in the manner of
// PX4's DataValidator (a state, the reason for it, since when, counters, a confidence) plus
// the group-level view (how much FDI the remaining sensors allow, the specific force).
// One struct, fixed size, so the daemon can copy and serialise it without allocation.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "fdi/epoch_result.hpp"
#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

enum class SensorState : std::uint8_t {
  ok,       // in use, consistent with the others
  suspect,  // in use, evidence against it is building but not yet conclusive
  faulty,   // isolated; latched until an explicit reset; excluded from then on
  stale,    // no data for longer than the stale timeout; excluded, not blamed
  invalid,  // the node says its sample is not valid (flags, INT32_MIN); excluded, not blamed
  // Not judged yet: no value has reached FDI (start-up), or its node's clock model has not
  // settled, so its values are not trusted for parity. Excluded, not blamed; a state of its
  // own, not a reason on `ok`, so a client that reads only `state` does not take an unchecked
  // sensor for a healthy one.
  settling,
};

enum class HealthReason : std::uint8_t {
  none,
  // faulty: isolated by parity as a single fault / as one of a pair; suspect: the hypothesis
  // the evidence points at (the single sensor / the pair), not yet conclusive.
  parity_single,
  parity_double,
  flat_line,              // the same value for too many epochs: stuck
  no_data,                // stale
  no_measurement,         // the node sent INT32_MIN
  node_saturated,         // node flag: saturated
  node_self_test_failed,  // node flag: self-test failed
  node_over_temperature,  // node flag: over-temperature
  non_finite,             // a value that is NaN or infinite reached the engine
  bias_drift,             // its tracked bias walked past the configured bound
  not_judged,             // settling: no value has reached FDI yet (start-up, or after a reset)
  clock_settling,         // settling: frames arrive, the node's clock model is not settled yet
  dynamics,               // ok or suspect, but the alignment's uncertainty dominates its variance: weak evidence
};

// How much fault detection and isolation the sensors in use still allow.
enum class FdiCapability : std::uint8_t {
  single_and_double,  // 6 or more sensors
  single_only,        // 5
  detection_only,     // 4: a fault can be seen, not located
  none,               // 3 or fewer: no redundancy left
  // Below single_and_double only because sensors are still settling: with them the capability
  // would be higher (the first seconds of a start, a node rebooting). Not a failure.
  settling,
};

// What the decision that isolated last was: the EPSA classes of the paper's Table 1 for the
// per-epoch detectors, and the kinds of decision the other checks make (each is its own
// hypothesis, not an EPSA group pattern).
enum class IsolationClass : std::uint8_t {
  none,               // nothing isolated yet
  fault1,             // epsa / modified-epsa: single fault (all groups but one detect)
  fault2,             // epsa / modified-epsa: double fault (every group detects)
  fault3,             // epsa / modified-epsa: double fault with cancelling parity
  sequential_single,  // the sequential detector's single-fault hypothesis
  sequential_pair,    // the sequential detector's pair hypothesis
  bias_drift,         // a tracked bias past fdi.bias_limit_mps2
  flat_line,          // a value repeated for fdi.flat_line_epochs epochs
};

enum class DetectorKind : std::uint8_t {
  epsa,           // the paper's EPSA per epoch, with a k-of-n persistence rule
  modified_epsa,  // the paper's Modified-EPSA per epoch, with the same persistence rule
  sequential,     // evidence accumulated over epochs (docs/fdi.md)
};

std::string_view to_string(SensorState s);
std::string_view to_string(HealthReason r);
std::string_view to_string(FdiCapability c);
std::string_view to_string(DetectorKind k);
std::string_view to_string(IsolationClass c);
// The parity-space method the detector's per-epoch core runs (HEALTH `method`): the
// sequential detector scores EPSA's groups on windowed residuals, the others are their names.
Method parity_method_of(DetectorKind k);
bool parse_detector_kind(std::string_view name, DetectorKind& out);

struct SensorHealth {
  SensorState state = SensorState::settling;
  HealthReason reason = HealthReason::not_judged;
  std::int64_t since_ns = 0;         // epoch time at which the state was entered (the isolation time for faulty)
  double fault_estimate_mps2 = 0.0;  // latest least-squares fault magnitude (0 when none)
  double fault_sigma_mps2 = 0.0;     // its standard uncertainty, 1 sigma (0 when none)
  std::int64_t onset_ns = 0;         // estimated onset of the fault (0: none, or not estimable)
  double bias_estimate_mps2 = 0.0;   // tracked slow bias, subtracted before FDI (0: tracking off)
  // In [0, 1], the engine's belief in what `state` says: ok / suspect, that the sensor is
  // healthy (1 - evidence against it relative to the isolation threshold); faulty, that it is
  // the faulty one (from the isolating decision's margin over the next explanation); stale /
  // invalid, 1 (observed, not inferred); settling, 0 (no verdict yet). docs/protocol.md.
  double confidence = 0.0;
  bool in_use = false;  // took part in this epoch's FDI
  std::uint64_t epochs_in_use = 0;
  std::uint64_t epochs_suspect = 0;
  std::uint64_t epochs_missing = 0;  // no value this epoch (late, lost) while not stale
  std::uint64_t epochs_stale = 0;
  std::uint64_t epochs_invalid = 0;
  std::uint64_t isolations = 0;  // times it was isolated (a reset allows more than one)
};

struct HealthStatus {
  std::int64_t time_ns = 0;  // the epoch's host time, passed in
  std::uint64_t epoch = 0;   // epochs processed, starting at 1
  DetectorKind detector = DetectorKind::sequential;
  int sensor_count = 0;
  std::array<SensorHealth, kMaxSensors> sensors{};

  SensorSet in_use;
  FdiCapability capability = FdiCapability::single_and_double;
  // A fault is detected but the sensors in use cannot say which (4 in use, or a double fault
  // with 5): the integrator must know the estimate is suspect.
  bool fault_present_not_isolable = false;
  SensorSet isolated_this_epoch;                         // newly latched faulty this epoch
  IsolationClass last_isolation = IsolationClass::none;  // of the decision that isolated last
  std::uint64_t isolations_total = 0;

  bool specific_force_valid = false;
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d specific_force_covariance = Eigen::Matrix3d::Zero();

  // Whether any sensor's state or reason, the capability or the not-isolable flag differs
  // from the previous epoch: the daemon pushes a HEALTH object to watchers when it does.
  bool changed = false;
};

}  // namespace rimu::fdi
