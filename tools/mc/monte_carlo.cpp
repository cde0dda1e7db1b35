#include "tools/mc/monte_carlo.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fdi/noise_model.hpp"

namespace rimu::mc {
namespace {

// Work is handed out in blocks so threads rarely touch the shared counter; a block's trials
// are the same whoever takes it.
constexpr std::int64_t kTrialsPerBlock = 512;

struct Worker {
  Worker(const fdi::Geometry& geometry, const MonteCarloSettings& s, bool with_psa)
      : noise(fdi::NoiseModel::uniform(geometry.sensor_count(), s.conditions.sigma_mps2)),
        model(geometry, s.conditions),
        modified(geometry, noise, {fdi::Method::modified_epsa, s.false_alarm_probability, s.dsd_threshold_sigma}),
        psa(geometry, noise, {fdi::Method::psa, s.false_alarm_probability, s.dsd_threshold_sigma}),
        run_psa(with_psa) {}

  void run_trials(const FaultScenario& scenario, std::uint64_t seed, std::int64_t begin, std::int64_t end) {
    const auto n = static_cast<std::size_t>(model.sensor_count());
    const fdi::SensorSet all = fdi::SensorSet::first(model.sensor_count());
    const int first = scenario.first_sensor();
    for (std::int64_t t = begin; t < end; ++t) {
      TrialRandom random(seed, static_cast<std::uint64_t>(t));
      model.draw(scenario, random, epochs);
      const fdi::EpochInput input{std::span<const double>(epochs.current_mps2.data(), n), all,
                                  std::span<const double>(epochs.previous_mps2.data(), n), all};
      modified.evaluate(input, result);
      outcome.epsa.add(result.epsa_class, result.epsa_isolated, scenario.faulty, first);
      outcome.modified_epsa.add(result.fault_class, result.isolated, scenario.faulty, first);
      if (run_psa) {
        psa.evaluate(input, result);
        outcome.psa.add(result.fault_class, result.isolated, scenario.faulty, first);
      }
    }
  }

  fdi::NoiseModel noise;
  TrialModel model;
  fdi::ExtendedParitySpace modified;
  fdi::ExtendedParitySpace psa;
  bool run_psa;
  EpochPair epochs;
  fdi::EpochResult result;
  ScenarioOutcome outcome;
};

void merge(ScenarioOutcome& into, const ScenarioOutcome& from) {
  into.psa += from.psa;
  into.epsa += from.epsa;
  into.modified_epsa += from.modified_epsa;
}

}  // namespace

const OutcomeTally& ScenarioOutcome::of(fdi::Method m) const {
  switch (m) {
    case fdi::Method::psa: return psa;
    case fdi::Method::epsa: return epsa;
    case fdi::Method::modified_epsa: return modified_epsa;
  }
  return epsa;
}

MonteCarlo::MonteCarlo(const MonteCarloSettings& settings) : settings_(settings), geometry_(fdi::Geometry::cone()) {
  const TrialConditions& c = settings.conditions;
  if (!std::isfinite(c.sigma_mps2) || c.sigma_mps2 <= 0.0) {
    throw std::invalid_argument("sigma " + std::to_string(c.sigma_mps2) + " m/s^2 must be finite and positive");
  }
  if (!std::isfinite(c.motion_sigma_mps2) || c.motion_sigma_mps2 < 0.0) {
    throw std::invalid_argument("motion " + std::to_string(c.motion_sigma_mps2) +
                                " m/s^2 must be finite and non-negative");
  }
  if (!std::isfinite(c.misalignment_mrad) || c.misalignment_mrad < 0.0) {
    throw std::invalid_argument("misalignment " + std::to_string(c.misalignment_mrad) +
                                " mrad must be finite and non-negative");
  }
  if (settings.threads < 1) {
    throw std::invalid_argument("threads " + std::to_string(settings.threads) + " must be at least 1");
  }
  // Let the engine validate the probability and T2 now rather than inside a worker thread.
  const Worker probe(geometry_, settings_, false);
}

ScenarioOutcome MonteCarlo::run(const FaultScenario& scenario, std::int64_t trials, bool with_psa) const {
  if (trials < 0) throw std::invalid_argument("trials " + std::to_string(trials) + " must not be negative");
  const std::int64_t blocks = (trials + kTrialsPerBlock - 1) / kTrialsPerBlock;
  const int threads = static_cast<int>(std::min<std::int64_t>(settings_.threads, std::max<std::int64_t>(blocks, 1)));
  std::atomic<std::int64_t> next_block{0};
  auto work = [&](Worker& worker) {
    for (std::int64_t b = next_block.fetch_add(1); b < blocks; b = next_block.fetch_add(1)) {
      const std::int64_t begin = b * kTrialsPerBlock;
      worker.run_trials(scenario, settings_.seed, begin, std::min(trials, begin + kTrialsPerBlock));
    }
  };

  std::vector<Worker> workers;
  workers.reserve(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i) workers.emplace_back(geometry_, settings_, with_psa);
  {
    std::vector<std::jthread> helpers;
    for (std::size_t i = 1; i < workers.size(); ++i) helpers.emplace_back(work, std::ref(workers[i]));
    work(workers[0]);
  }
  ScenarioOutcome total;
  for (const Worker& w : workers) merge(total, w.outcome);
  return total;
}

}  // namespace rimu::mc
