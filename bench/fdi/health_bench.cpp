// Cost of the online health engine per epoch, beside the per-epoch core it wraps: core plus
// detector within 500 ns per epoch (issue 14). The Aligned case gives every reading an alignment
// sigma (as under motion), so every epoch takes the detector's weighed path. The Detecting cases
// time the sequential detector alone on epochs where it detects, weighed, so its decision (the
// windows' judgement, the persistence rules) runs every epoch: a detector does not latch, so the
// fault stays in and every epoch is alike.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "fdi/health/health_engine.hpp"

namespace {

using namespace rimu::fdi;

constexpr int kEpochs = 4096;
constexpr double kSigma = 0.01;

std::vector<std::array<SensorReading, 7>> healthy_recording(const Geometry& g, bool aligned = false) {
  std::vector<std::array<SensorReading, 7>> rec(kEpochs);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> share(0.1, 3.0);
  for (auto& epoch : rec) {
    const Eigen::Vector3d x(0.2 * normal(rng), 0.2 * normal(rng), 9.81);
    for (int k = 0; k < 7; ++k) {
      const double a = aligned ? kSigma * share(rng) : 0.0;
      epoch[static_cast<std::size_t>(k)] = {g.axis(k).dot(x) + kSigma * normal(rng) + a * normal(rng), a,
                                            ReadingStatus::fresh, 0};
    }
  }
  return rec;
}

void BM_CoreModifiedEpsa7(benchmark::State& state) {
  const Geometry g = Geometry::cone();
  ExtendedParitySpace core(g, NoiseModel::uniform(7, kSigma), {});
  const auto rec = healthy_recording(g);
  std::array<double, 7> m{}, prev{};
  EpochResult result;
  std::size_t e = 0;
  for (auto _ : state) {
    for (int k = 0; k < 7; ++k) m[static_cast<std::size_t>(k)] = rec[e][static_cast<std::size_t>(k)].value_mps2;
    core.evaluate({m, SensorSet::first(7), prev, SensorSet::first(7)}, result);
    prev = m;
    benchmark::DoNotOptimize(result.isolated);
    if (++e == rec.size()) e = 0;
  }
}

void run_engine(benchmark::State& state, DetectorKind kind, bool track_bias = true, bool aligned = false) {
  const Geometry g = Geometry::cone();
  HealthEngineSettings settings;
  settings.detector = kind;
  if (!track_bias) settings.bias_time_constant_epochs = 0;
  HealthEngine engine(g, NoiseModel::uniform(7, kSigma), settings);
  const auto rec = healthy_recording(g, aligned);
  std::size_t e = 0;
  std::int64_t t = 0;
  for (auto _ : state) {
    const HealthStatus& s = engine.update(t += 10'000'000, rec[e]);
    benchmark::DoNotOptimize(s.changed);
    if (++e == rec.size()) e = 0;
  }
}

// The detector's inputs for a weighed recording with a fault on sensor 3 (index 2) and, for
// `artefact`, one that swings (an under-reported manoeuvre: detected, refused as not persistent).
struct DetectorInputs {
  std::vector<std::array<double, 7>> residuals;
  std::vector<std::array<double, 7>> alignment;
  std::vector<std::array<double, 7>> values;
};

DetectorInputs detecting_recording(const Geometry& g, bool artefact) {
  ExtendedParitySpace core(g, NoiseModel::uniform(7, kSigma), {});
  const auto rec = healthy_recording(g, true);
  DetectorInputs in;
  EpochResult result;
  for (std::size_t e = 0; e < rec.size(); ++e) {
    std::array<double, 7> m{}, a{};
    for (int k = 0; k < 7; ++k) {
      m[static_cast<std::size_t>(k)] = rec[e][static_cast<std::size_t>(k)].value_mps2;
      a[static_cast<std::size_t>(k)] = rec[e][static_cast<std::size_t>(k)].alignment_sigma_mps2;
    }
    m[2] += artefact ? 8 * kSigma * std::sin(0.2 * static_cast<double>(e)) : 8 * kSigma;
    core.evaluate({m, SensorSet::first(7)}, result);
    std::array<double, 7> r{};
    std::copy_n(core.whitened_residuals().begin(), 7, r.begin());
    in.residuals.push_back(r);
    in.alignment.push_back(a);
    in.values.push_back(m);
  }
  return in;
}

void run_detector(benchmark::State& state, bool artefact) {
  const Geometry g = Geometry::cone();
  SequentialDetector detector(g, NoiseModel::uniform(7, kSigma), {});
  const DetectorInputs in = detecting_recording(g, artefact);
  std::size_t e = 0;
  std::int64_t detected = 0;
  std::int64_t epochs = 0;
  for (auto _ : state) {
    const SequentialDecision& d =
        detector.update(SensorSet::first(7), in.residuals[e], 1.0, in.alignment[e], in.values[e]);
    benchmark::DoNotOptimize(d.isolate);
    detected += d.detected;
    ++epochs;
    if (++e == in.residuals.size()) e = 0;
  }
  state.counters["detected_share"] = epochs > 0 ? static_cast<double>(detected) / static_cast<double>(epochs) : 0.0;
}

void BM_HealthEngineSequential7(benchmark::State& s) { run_engine(s, DetectorKind::sequential); }
void BM_HealthEngineModifiedEpsa7(benchmark::State& s) { run_engine(s, DetectorKind::modified_epsa); }
// What bias tracking (docs/fdi.md section 6) costs: the same without it.
void BM_HealthEngineSequential7NoBiasTracking(benchmark::State& s) { run_engine(s, DetectorKind::sequential, false); }
void BM_HealthEngineSequential7Aligned(benchmark::State& s) { run_engine(s, DetectorKind::sequential, true, true); }
// A persistent 8 sigma bias, isolated every epoch; and the same swinging, refused every epoch.
void BM_SequentialDetector7AlignedDetectingFault(benchmark::State& s) { run_detector(s, false); }
void BM_SequentialDetector7AlignedDetectingArtefact(benchmark::State& s) { run_detector(s, true); }

BENCHMARK(BM_CoreModifiedEpsa7);
BENCHMARK(BM_HealthEngineSequential7);
BENCHMARK(BM_HealthEngineModifiedEpsa7);
BENCHMARK(BM_HealthEngineSequential7NoBiasTracking);
BENCHMARK(BM_HealthEngineSequential7Aligned);
BENCHMARK(BM_SequentialDetector7AlignedDetectingFault);
BENCHMARK(BM_SequentialDetector7AlignedDetectingArtefact);

}  // namespace

BENCHMARK_MAIN();
