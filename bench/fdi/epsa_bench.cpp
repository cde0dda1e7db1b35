// One full FDI epoch: for 7 sensors, FD of the full set, 7 six-sensor and 21 five-sensor
// groups, FDN, classification, DSD (Modified-EPSA), and the fault and specific-force
// estimates. Inputs cycle through pre-drawn noisy epochs, a tenth of them faulty, so branch
// prediction sees a realistic mix rather than one repeated vector.

#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "fdi/extended_parity_space.hpp"

namespace {

using namespace rimu::fdi;

constexpr int kEpochs = 4096;
constexpr double kSigma = 0.01;

struct Recording {
  int n = 0;
  std::vector<double> m;  // kEpochs x n
};

Recording record(const Geometry& g) {
  Recording r;
  r.n = g.sensor_count();
  r.m.resize(static_cast<std::size_t>(kEpochs) * static_cast<std::size_t>(r.n));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> sensor(0, r.n - 1);
  for (int e = 0; e < kEpochs; ++e) {
    const Eigen::Vector3d x(0.2 * normal(rng), 0.2 * normal(rng), 9.81);
    double* row = &r.m[static_cast<std::size_t>(e) * static_cast<std::size_t>(r.n)];
    for (int k = 0; k < r.n; ++k) row[k] = g.axis(k).dot(x) + kSigma * normal(rng);
    if (e % 10 == 0) row[sensor(rng)] += 20 * kSigma;
    if (e % 20 == 0) row[sensor(rng)] += 20 * kSigma;
  }
  return r;
}

void run(benchmark::State& state, int n, Method method, SensorSet unavailable) {
  const Geometry g = Geometry::cone(n);
  EpsaSettings settings;
  settings.method = method;
  ExtendedParitySpace engine(g, NoiseModel::uniform(n, kSigma), settings);
  const Recording rec = record(g);
  const SensorSet available = SensorSet::first(n).without(unavailable);
  EpochResult result;
  int e = 1;
  for (auto _ : state) {
    const auto now = static_cast<std::size_t>(e) * static_cast<std::size_t>(n);
    const auto before = static_cast<std::size_t>(e - 1) * static_cast<std::size_t>(n);
    const EpochInput input{std::span(&rec.m[now], static_cast<std::size_t>(n)), available,
                           std::span(&rec.m[before], static_cast<std::size_t>(n)), available};
    engine.evaluate(input, result);
    benchmark::DoNotOptimize(result.isolated);
    benchmark::ClobberMemory();
    if (++e == kEpochs) e = 1;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ModifiedEpsaEpoch7(benchmark::State& s) { run(s, 7, Method::modified_epsa, {}); }
void BM_ModifiedEpsaEpoch7_OneUnavailable(benchmark::State& s) { run(s, 7, Method::modified_epsa, SensorSet{3}); }
void BM_EpsaEpoch7(benchmark::State& s) { run(s, 7, Method::epsa, {}); }
void BM_PsaEpoch7(benchmark::State& s) { run(s, 7, Method::psa, {}); }
void BM_ModifiedEpsaEpoch16(benchmark::State& s) { run(s, 16, Method::modified_epsa, {}); }

BENCHMARK(BM_ModifiedEpsaEpoch7);
BENCHMARK(BM_ModifiedEpsaEpoch7_OneUnavailable);
BENCHMARK(BM_EpsaEpoch7);
BENCHMARK(BM_PsaEpoch7);
BENCHMARK(BM_ModifiedEpsaEpoch16);

}  // namespace

BENCHMARK_MAIN();
