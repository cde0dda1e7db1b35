#pragma once
// The online experiments of the health-engine issue: the engine (fdi/health/) run epoch by
// epoch at 100 Hz, as the daemon runs it, rather than the paper's one-shot trials.
// - A fault trial: `warmup` healthy epochs, then a step fault on the chosen sensors for
//   `horizon` epochs. Success is "exactly the faulty set latched within the horizon, nothing
//   else ever latched"; latency counts epochs after onset (0 = the onset epoch itself).
// - The healthy run: one long fault-free stream per thread; every latch is a false isolation
//   (the engine is reset after it and the stream goes on).
// Every trial and stream draws from TrialRandom(seed, index): results never depend on threads.

#include <cstdint>
#include <string>
#include <vector>

#include "fdi/health/health_engine.hpp"
#include "fdi/sensor_set.hpp"
#include "tools/mc/trial_model.hpp"

namespace rimu::mc {

struct OnlineSettings {
  static constexpr int kDefaultHorizonEpochs = 50;
  static constexpr int kDefaultWarmupEpochs = 100;
  static constexpr double kEpochRateHz = 100.0;

  fdi::HealthEngineSettings engine;  // detector, per-epoch core settings, persistence
  double sigma_mps2 = 0.01;
  // Amplitude of a smooth manoeuvre (three sinusoids, 0.2-0.5 Hz, random phases per trial)
  // added to gravity, m/s^2 per axis; 0 = a vehicle at rest.
  double manoeuvre_mps2 = 0.0;
  // Each sensor's bias walks by this much per sqrt(s) (rimu-sim's healthy scenarios: 2e-4).
  double bias_walk_mps2_per_sqrt_s = 0.0;
  // The alignment's timing error, s rms per sensor and epoch, times the signal's slope: a value
  // error under motion, reported as the reading's alignment sigma unless report_alignment is off.
  double timing_error_s = 0.0;
  bool report_alignment = true;
  int horizon_epochs = kDefaultHorizonEpochs;
  int warmup_epochs = kDefaultWarmupEpochs;
  std::uint64_t seed = 20090805;
  int threads = 1;
};

struct OnlineRow {
  std::string method;
  fdi::SensorSet faulty;
  double fault_to_noise = 0.0;
  std::int64_t trials = 0;
  int horizon_epochs = 0;
  std::int64_t isolated_within_horizon = 0;  // exactly the faulty set, nothing else
  std::int64_t false_isolations = 0;         // trials in which a healthy sensor was latched
  std::int64_t partial = 0;                  // some but not all faulty sensors latched, nothing wrong
  double latency_median = -1.0;              // epochs after onset, over successful trials; -1 if none
  double latency_p95 = -1.0;
};

// A healthy stream's isolations: false are those of a sensor whose bias (the walk) is within
// the bias budget (the engine's bias_limit_mps2: the datasheet states no bias spec, and this is
// the configuration's statement of it); an isolation of a sensor that walked beyond it is a
// real fault found, counted apart, and left latched while the other sensors go on.
struct HealthyRow {
  std::string method;
  std::int64_t epochs = 0;
  std::int64_t false_isolations = 0;
  std::int64_t out_of_spec_isolations = 0;
};

OnlineRow run_online(const OnlineSettings& settings, fdi::SensorSet faulty, double fault_to_noise, FaultSigns signs,
                     std::int64_t trials);
HealthyRow run_online_healthy(const OnlineSettings& settings, std::int64_t epochs);

void write_online_csv_header(std::ostream& out);
void write_online_csv_row(std::ostream& out, const OnlineRow& row);
void write_online_text(std::ostream& out, const std::vector<OnlineRow>& rows);
void write_healthy_csv(std::ostream& out, const std::vector<HealthyRow>& rows);
void write_healthy_text(std::ostream& out, const std::vector<HealthyRow>& rows);

}  // namespace rimu::mc
