// rimu-mc's cost: one trial (draw + Modified-EPSA, which yields EPSA too), and Table 2
// (6 pairs x 10,000 trials) on one and two threads, in-process.

#include <benchmark/benchmark.h>

#include "fdi/noise_model.hpp"
#include "tools/mc/experiments.hpp"
#include "tools/mc/paper_preset.hpp"

namespace rimu::mc {
namespace {

MonteCarloSettings preset(int threads) {
  MonteCarloSettings s;
  s.false_alarm_probability = paper_preset::kFalseAlarmProbability;
  s.dsd_threshold_sigma = paper_preset::kDsdThresholdSigma;
  s.threads = threads;
  return s;
}

void BM_TrialDraw(benchmark::State& state) {
  const TrialModel model(fdi::Geometry::cone(), TrialConditions{});
  const FaultScenario scenario{fdi::SensorSet{0, 1}, 5.0, FaultSigns::same};
  EpochPair e;
  std::uint64_t t = 0;
  for (auto _ : state) {
    TrialRandom r(1, t++);
    model.draw(scenario, r, e);
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_TrialDraw);

void BM_TrialDrawAndEvaluate(benchmark::State& state) {
  const fdi::Geometry cone = fdi::Geometry::cone();
  const TrialModel model(cone, TrialConditions{});
  fdi::ExtendedParitySpace engine(cone, fdi::NoiseModel::uniform(7, 0.01), {fdi::Method::modified_epsa, 0.08, 3.0});
  const FaultScenario scenario{fdi::SensorSet{0, 1}, 5.0, FaultSigns::same};
  EpochPair e;
  fdi::EpochResult result;
  std::uint64_t t = 0;
  for (auto _ : state) {
    TrialRandom r(1, t++);
    model.draw(scenario, r, e);
    engine.evaluate({std::span<const double>(e.current_mps2.data(), 7), fdi::SensorSet::first(7),
                     std::span<const double>(e.previous_mps2.data(), 7), fdi::SensorSet::first(7)},
                    result);
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_TrialDrawAndEvaluate);

void BM_Table2(benchmark::State& state) {
  const MonteCarlo mc(preset(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    auto rows = run_pair_table(mc, 10.0, FaultSigns::same, 10000, false);
    benchmark::DoNotOptimize(rows);
  }
  state.SetItemsProcessed(state.iterations() * 60000);
}
BENCHMARK(BM_Table2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace rimu::mc

BENCHMARK_MAIN();
