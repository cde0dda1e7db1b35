#pragma once
// Runs the trials of one scenario through PSA, EPSA and Modified-EPSA on both cores.
// One Modified-EPSA evaluation yields the EPSA decision too (its stage 1, epsa_class and
// epsa_isolated), so the two methods are always compared on the very same trials.

#include <cstdint>

#include "fdi/extended_parity_space.hpp"
#include "fdi/geometry.hpp"
#include "tools/mc/outcome_tally.hpp"
#include "tools/mc/trial_model.hpp"

namespace rimu::mc {

struct MonteCarloSettings {
  static constexpr std::uint64_t kDefaultSeed = 20090805;  // the paper's acceptance date

  double false_alarm_probability = fdi::EpsaSettings::kDefaultFalseAlarmProbability;
  double dsd_threshold_sigma = fdi::EpsaSettings::kDefaultDsdThresholdSigma;
  TrialConditions conditions;
  std::uint64_t seed = kDefaultSeed;
  int threads = 1;
};

struct ScenarioOutcome {
  OutcomeTally psa;  // empty unless asked for: PSA needs an engine of its own
  OutcomeTally epsa;
  OutcomeTally modified_epsa;
  const OutcomeTally& of(fdi::Method m) const;
};

class MonteCarlo {
 public:
  // Throws fdi::ConfigurationError for settings the engine refuses (probability, T2) and
  // std::invalid_argument for a non-positive sigma, a negative motion or no threads.
  explicit MonteCarlo(const MonteCarloSettings& settings);

  const MonteCarloSettings& settings() const { return settings_; }
  const fdi::Geometry& geometry() const { return geometry_; }

  // Trials 0 .. trials-1 of `scenario`; trial i always draws the same numbers for a seed,
  // so the same index under another scenario sees the same noise (common random numbers:
  // the curves of a sweep differ by the fault alone).
  ScenarioOutcome run(const FaultScenario& scenario, std::int64_t trials, bool with_psa) const;

 private:
  MonteCarloSettings settings_;
  fdi::Geometry geometry_;
};

}  // namespace rimu::mc
