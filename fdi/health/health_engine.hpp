#pragma once
// The online health engine: per-epoch FDI turned into latched per-sensor health, with
// exclusion of stale and invalid sensors, reconfiguration as sensors are lost, a flat-line
// (stuck) check, and a choice of detector. Pure: time is an argument, no I/O, no allocation
// per epoch after construction.

#include <cstdint>
#include <memory>
#include <span>

#include "fdi/extended_parity_space.hpp"
#include "fdi/geometry.hpp"
#include "fdi/health/sequential_detector.hpp"
#include "fdi/health/health_status.hpp"
#include "fdi/health/residual_bias_tracker.hpp"
#include "fdi/noise_model.hpp"

namespace rimu::fdi {

// One sensor's input for one epoch, as the timestamp alignment delivers it.
enum class ReadingStatus : std::uint8_t {
  fresh,     // a value for this epoch
  missing,   // no value this epoch (late or lost), but the sensor is not stale
  stale,     // no data for longer than the stale timeout
  invalid,   // the node flagged the sample (see node_flags / no_measurement)
  settling,  // the node sends, but its timing is not trusted yet (clock model settling)
};

// Same bit values as the node protocol's byte 7 bits 4-6, shifted down (drivers' NodeStatusFlag).
enum ReadingFlag : std::uint8_t {
  kReadingSaturated = 1U << 0,
  kReadingSelfTestFailed = 1U << 1,
  kReadingOverTemperature = 1U << 2,
  kReadingNoMeasurement = 1U << 3,  // INT32_MIN
};

struct SensorReading {
  double value_mps2 = 0.0;
  // Uncertainty the timestamp alignment adds to value_mps2 this epoch (1 sigma, m/s^2), on top
  // of the sensor's own noise (NoiseModel); 0: none known.
  double alignment_sigma_mps2 = 0.0;
  ReadingStatus status = ReadingStatus::fresh;
  std::uint8_t flags = 0;  // ReadingFlag bits
};

struct HealthEngineSettings {
  static constexpr int kDefaultPersistenceK = 3;     // epsa / modified-epsa: isolate when
  static constexpr int kDefaultPersistenceN = 5;     // named in k of the last n epochs
  static constexpr int kDefaultFlatLineEpochs = 50;  // identical values before "stuck"
  // Bias tracking (residual_bias_tracker.hpp): 2000 epochs is 30 times the longest detection
  // window, so a fault being judged is at most 3 % absorbed, while the bias walk left in the
  // residual stays near 0.06 sigma at 100 Hz and 0.03 sigma at 1 kHz (docs/fdi.md).
  static constexpr int kDefaultBiasTimeConstantEpochs = 2000;
  static constexpr double kDefaultBiasLimitMps2 = 0.03;
  // A suspect stays suspect until the evidence against it has been gone this long (ns): under
  // motion the detector names a sensor for a few epochs, lets go and names it again while one
  // manoeuvre lasts, and an integrator reads each entry into `suspect` as an event. A time, not a
  // count of epochs, so every sample rate holds alike (docs/fdi.md section 7).
  static constexpr std::int64_t kSuspectHoldNs = 1'000'000'000;

  DetectorKind detector = DetectorKind::sequential;
  EpsaSettings epsa;  // per-epoch core settings (false-alarm probability, T2)
  int persistence_k = kDefaultPersistenceK;
  int persistence_n = kDefaultPersistenceN;
  int flat_line_epochs = kDefaultFlatLineEpochs;  // 0 disables the check
  SequentialSettings sequential;                  // the sequential detector's thresholds
  bool estimate_noise_online = false;             // scale the configured sigmas from healthy parity, bounded
  int bias_time_constant_epochs = kDefaultBiasTimeConstantEpochs;  // 0: no tracking (the paper's parity)
  double bias_limit_mps2 = kDefaultBiasLimitMps2;  // each sensor's bias budget (bias_drift: beyond_budget)
};

class HealthEngine {
 public:
  // Throws ConfigurationError for inconsistent settings (k > n, probabilities outside (0, 1)...).
  HealthEngine(const Geometry& geometry, const NoiseModel& noise, const HealthEngineSettings& settings);
  ~HealthEngine();
  HealthEngine(HealthEngine&&) noexcept;
  HealthEngine& operator=(HealthEngine&&) noexcept;

  int sensor_count() const;
  // One epoch: `readings` holds sensor_count() entries (std::invalid_argument otherwise).
  const HealthStatus& update(std::int64_t time_ns, std::span<const SensorReading> readings);
  const HealthStatus& status() const;
  // The per-epoch core's verdict of the last epoch (diagnostics; empty for the sequential
  // detector's own decisions).
  const EpochResult& last_epoch_result() const;
  // The sequential detector's last decision, its per-sensor evidence among it (all zero when
  // the detector is epsa or modified-epsa).
  const SequentialDecision& last_sequential_decision() const;

  // Clears a latched fault (0-based sensor); false if the index is out of range. The sensor
  // is settling/not_judged (confidence 0) until its next fresh epoch rejoins it to FDI.
  bool reset(int sensor, std::int64_t time_ns);
  void reset_all(std::int64_t time_ns);

  // Takes over what an engine of the same sensors reported last (its status()): latched faults
  // stay latched with their reason, time and estimate, counters and the epoch count go on. A
  // reload of the configuration builds a new engine and must not release a fault. Accumulated
  // evidence does not carry: a suspect sensor starts again as ok. False (nothing taken) when
  // the sensor count differs.
  bool carry_over(const HealthStatus& previous);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rimu::fdi
