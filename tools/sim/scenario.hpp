#pragma once
// A scenario as read from its TOML file (docs/sim.md): everything rimu-sim simulates, already
// checked. Values the file leaves to chance (a node's clock offset, drift, phase) stay empty
// here and are drawn from the seed when the simulation starts (node_parameters.hpp).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rimu::sim {

inline constexpr double kStandardGravity_mps2 = 9.80665;
inline constexpr double kMinRate_hz = 10.0;                     // the range: 10 Hz ...
inline constexpr double kMaxRate_hz = 1000.0;                   // ... to 1 kHz (protocol.md: "up to 1 kHz")
inline constexpr double kDefaultRate_hz = 100.0;                // protocol.md's default
inline constexpr double kDefaultStartTime_s = 1'700'000'000.0;  // CLOCK_REALTIME of t = 0
inline constexpr double kMaxDuration_s = 7.0 * 24.0 * 3600.0;   // a week: far past any use
inline constexpr std::uint32_t kDefaultCanIdBase = 0x100;
inline constexpr int kDefaultNodeCount = 7;
inline constexpr double kDefaultDriftLimit_ppm = 100.0;      // protocol.md: within +/-100 ppm
inline constexpr double kDefaultRebootGap_s = 0.02;          // boot time of a small MCU
inline constexpr double kDefaultRebootClockMax_us = 1000.0;  // "restarts near 0"
inline constexpr double kDefaultSigma_mps2 = 0.01;
inline constexpr double kDefaultRange_mps2 = 16.0 * kStandardGravity_mps2;  // a +/-16 g part
// The int32 field at 1e-6 m/s^2 per LSB holds +/-2147.48 m/s^2; a range beyond could not be sent.
inline constexpr double kMaxRange_mps2 = 2147.0;
inline constexpr double kDefaultLatencyMin_ms = 0.1;  // protocol.md: "0.1 to 5 ms typically"
inline constexpr double kDefaultLatencyMax_ms = 5.0;
inline constexpr double kDefaultTailMax_ms = 50.0;  // "occasionally more"

enum class MotionKind : std::uint8_t {
  static_attitude,  // gravity only, at a fixed attitude
  sinusoids,        // gravity at the attitude plus sums of sinusoids per body axis
  trajectory,       // specific force from a CSV, interpolated
};

struct Sinusoid {
  int axis = 0;  // 0 = x, 1 = y, 2 = z (body frame)
  double amplitude_mps2 = 0.0;
  double frequency_hz = 0.0;
  double phase_deg = 0.0;
};

struct TrajectoryPoint {
  double time_s = 0.0;
  std::array<double, 3> specific_force_mps2{};
};

// Where a body axis of the RIMU takes its specific force from: column (0 = fx, 1 = fy, 2 = fz)
// of the trajectory CSV, with a sign. A recording from a sensor mounted another way round (the
// EuRoC ADIS16448 has x up) becomes the cone's z-up body frame.
struct AxisSource {
  int column = 0;
  double sign = 1.0;
};

enum class TrajectoryInterpolation : std::uint8_t {
  linear,  // between the CSV's rows, as given
  cubic,   // C1 cubic Hermite: the continuous signal a node's output filter saw (see below)
};

struct MotionSpec {
  MotionKind kind = MotionKind::static_attitude;
  // ZYX Euler angles of the body frame in a local level frame whose z points up, so a level
  // RIMU at rest measures f = (0, 0, +g).
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  double gravity_mps2 = kStandardGravity_mps2;
  std::vector<Sinusoid> sinusoids;
  std::string trajectory_path;  // as resolved against the scenario's folder
  // Body axis i takes CSV column trajectory_axes[i] (identity by default), applied at load.
  std::array<AxisSource, 3> trajectory_axes{{{0, 1.0}, {1, 1.0}, {2, 1.0}}};
  // The bandwidth of the nodes' output filter ([sensors] bandwidth_hz): when set, the loaded
  // trajectory is replaced at load by the filter's output on a fine uniform grid
  // (tools/sim/trajectory_shaping.hpp) and read back with the cubic interpolant.
  std::optional<double> output_bandwidth_hz;
  // Looping ([motion] loop): the flight repeats with this period (its length plus the gap back
  // to its first row); 0 = no loop, the CSV must then cover the whole scenario.
  double loop_period_s = 0.0;
  TrajectoryInterpolation interpolation = TrajectoryInterpolation::linear;
  std::vector<TrajectoryPoint> trajectory;
};

enum class CounterAfterReboot : std::uint8_t {
  continues,  // the counter carries on without a gap (protocol.md's reboot signature)
  restarts,   // the counter starts again at 0
};

// One node's clock. Empty optionals are drawn from the seed.
struct NodeClockSpec {
  std::optional<double> offset_us;   // node clock reading at t = 0 (default: uniform over 2^24)
  std::optional<double> drift_ppm;   // default: uniform within +/- drift limit
  std::optional<double> phase_us;    // first sample this long after t = 0 (default: uniform in a period)
  std::optional<int> counter_start;  // default: uniform 0..15
  std::optional<double> reboot_at_s;
  double reboot_gap_s = kDefaultRebootGap_s;  // silent while booting
  CounterAfterReboot reboot_counter = CounterAfterReboot::continues;
  std::optional<double> reboot_clock_us;  // clock reading when it comes back (default: uniform 0..1 ms)
};

struct SensorSpec {
  double sigma_mps2 = kDefaultSigma_mps2;  // white noise
  double bias_mps2 = 0.0;                  // constant bias
  double bias_walk_mps2_per_sqrt_s = 0.0;  // bias random walk density
  double range_mps2 = kDefaultRange_mps2;  // clamps beyond +/- range, sets "saturated"
};

enum class FaultKind : std::uint8_t {
  bias,              // a step of magnitude_mps2
  ramp,              // drift of rate_mps2_per_s from the onset
  stuck,             // output frozen at the last value before the onset
  noise,             // white noise multiplied by noise_factor
  intermittent,      // a step of magnitude_mps2, on for on_s, off for off_s, repeating
  dropout,           // the node sends nothing (its counter keeps counting)
  self_test,         // the self-test-failed flag set
  over_temperature,  // the over-temperature flag set
  no_measurement,    // INT32_MIN instead of the value
};
inline constexpr int kFaultKindCount = 9;

std::string_view to_string(FaultKind kind);
bool parse_fault_kind(std::string_view name, FaultKind& out);

struct FaultSpec {
  int node = 0;  // 1-based
  FaultKind kind = FaultKind::bias;
  double onset_s = 0.0;
  std::optional<double> end_s;   // empty: to the end of the scenario (for good)
  double magnitude_mps2 = 0.0;   // bias, intermittent
  double rate_mps2_per_s = 0.0;  // ramp
  double noise_factor = 1.0;     // noise
  double on_s = 0.0;             // intermittent
  double off_s = 0.0;            // intermittent
  int source_line = 0;           // where the file declared it, for messages

  // Whether the fault is in effect at t (intermittent faults: also in an "on" period).
  bool active_at(double t_s) const;
};

struct LatencySpec {
  double min_ms = kDefaultLatencyMin_ms;
  double max_ms = kDefaultLatencyMax_ms;
  double tail_probability = 0.0;  // per frame: delayed uniformly in (max_ms, tail_max_ms] instead
  double tail_max_ms = kDefaultTailMax_ms;
};

enum class BusEventKind : std::uint8_t {
  error_warning,  // controller error counters reached 96
  error_passive,  // ... reached 128
  error_active,   // back to error-active
  bus_off,        // the controller left the bus: nothing is received for off_for_s
  restarted,      // the controller restarted after bus-off
  rx_overflow,    // the controller's receive buffer overflowed
  bus_error,      // a protocol violation (stuff error) on the bus
};

std::string_view to_string(BusEventKind kind);
bool parse_bus_event_kind(std::string_view name, BusEventKind& out);

struct BusEventSpec {
  double at_s = 0.0;
  BusEventKind kind = BusEventKind::error_warning;
  std::optional<double> off_for_s;  // bus_off only: back after this long (with a "restarted" frame)
};

// Frames that are not samples, each kind a Poisson stream at its rate.
struct BackgroundTrafficSpec {
  double standard_hz = 0.0;      // 11-bit data frames with identifiers no node uses
  double extended_hz = 0.0;      // 29-bit data frames
  double remote_hz = 0.0;        // RTR frames
  double fd_hz = 0.0;            // CAN FD frames
  double wrong_length_hz = 0.0;  // a node's identifier with a DLC other than 8

  double total_hz() const { return standard_hz + extended_hz + remote_hz + fd_hz + wrong_length_hz; }
};

struct BusSpec {
  LatencySpec latency;
  double drop_rate = 0.0;  // probability that a sample frame is lost on the bus
  std::vector<BusEventSpec> events;
  BackgroundTrafficSpec background;
};

// How the truth file's expected health is derived (docs/sim.md, "Expected health").
struct TruthCriteria {
  static constexpr double kDefaultDetectableSigmas = 5.0;
  static constexpr double kDefaultMarginalSigmas = 1.0;
  static constexpr double kDefaultMinDetect_s = 0.5;
  static constexpr int kDefaultFlatLineEpochs = 50;  // fdi HealthEngineSettings' default
  static constexpr double kDefaultStaleAfter_s = 0.5;

  double detectable_sigmas = kDefaultDetectableSigmas;  // a fault this large is caught
  double marginal_sigmas = kDefaultMarginalSigmas;      // below this it is not; between: marginal
  double min_detect_s = kDefaultMinDetect_s;            // ... when it lasts this long
  int flat_line_epochs = kDefaultFlatLineEpochs;        // identical values the stuck check needs
  double stale_after_s = kDefaultStaleAfter_s;          // silence that makes a node stale
};

inline constexpr std::array<std::string_view, 4> kExpectedStateNames = {"ok", "faulty", "stale", "invalid"};

struct Scenario {
  std::string source_path;
  std::string name;
  std::string description;
  std::optional<std::uint64_t> seed;  // --seed overrides
  double duration_s = 0.0;
  double rate_hz = kDefaultRate_hz;
  double start_time_s = kDefaultStartTime_s;
  std::string interface = "can0";
  std::uint32_t can_id_base = kDefaultCanIdBase;
  int node_count = kDefaultNodeCount;
  std::vector<std::array<double, 3>> axes;  // unit axes, node_count of them (the cone by default)
  double drift_limit_ppm = kDefaultDriftLimit_ppm;
  std::vector<NodeClockSpec> clocks;  // node_count
  std::vector<SensorSpec> sensors;    // node_count
  MotionSpec motion;
  BusSpec bus;
  std::vector<FaultSpec> faults;
  TruthCriteria truth;
  // [expected] states: what the scenario's author says the daemon ends in, one per node
  // (empty when not declared). The simulator only copies it into the truth file; the scenario
  // library test checks it against the derived truth.
  std::vector<std::string> declared_states;
};

}  // namespace rimu::sim
