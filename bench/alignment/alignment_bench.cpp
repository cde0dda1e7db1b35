// Throughput of the timestamp alignment (samples/s, one core): EpochAligner::push + poll per
// sample, as replay and the daemon drive it; and decode + align from encoded CAN frames, the
// issue's target being >= 5 million frames/s.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "drivers/alignment/epoch_aligner.hpp"
#include "drivers/transport/sample_codec.hpp"

namespace {

using rimu::drivers::NodeIdMap;
using rimu::drivers::NodeSample;
using rimu::drivers::ReceivedFrame;
using rimu::drivers::alignment::AlignedEpoch;
using rimu::drivers::alignment::AlignerConfig;
using rimu::drivers::alignment::EpochAligner;
using rimu::drivers::alignment::Interpolant;

constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;
constexpr int kNodes = 7;

// Seven free-running nodes (random clock offsets and sampling phases, +/-100 ppm drift),
// frames reaching the host 0.1-5 ms after sampling (1 % up to 30 ms more), in order per
// node, merged in receive order: what the aligner sees from a bus.
std::vector<NodeSample> bus_samples(double rate_hz, double seconds) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double period_us = 1e6 / rate_hz;
  const auto per_node = static_cast<std::size_t>(seconds * rate_hz);
  std::vector<NodeSample> all;
  all.reserve(per_node * kNodes);
  for (int k = 1; k <= kNodes; ++k) {
    const double drift = (unit(rng) * 2.0 - 1.0) * 100e-6;
    const double clock0_us = unit(rng) * 16'777'216.0;
    double instant_ns = unit(rng) * period_us * 1000.0;
    double last_receive_ns = 0.0;
    for (std::size_t i = 0; i < per_node; ++i) {
      double latency_ns = (100.0 + 4900.0 * unit(rng)) * 1000.0;
      if (unit(rng) < 0.01) latency_ns += unit(rng) * 30e6;
      last_receive_ns = std::max(instant_ns + latency_ns, last_receive_ns + 1000.0);
      NodeSample s;
      s.node = k;
      s.host_time_ns = kStart_ns + std::llround(last_receive_ns);
      s.node_time_us = static_cast<std::uint32_t>(
          static_cast<std::uint64_t>(std::llround(clock0_us + static_cast<double>(i) * period_us)) & 0xFFFFFF);
      s.counter = static_cast<std::uint8_t>(i & 0x0F);
      s.has_value = true;
      s.specific_force_mps2 = std::round(1e6 * std::sin(instant_ns * 1e-9 * 6.28)) * 1e-6;
      all.push_back(s);
      instant_ns += period_us * 1000.0 / (1.0 + drift);
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const NodeSample& a, const NodeSample& b) { return a.host_time_ns < b.host_time_ns; });
  return all;
}

AlignerConfig config_for(double rate_hz, Interpolant interpolant = AlignerConfig{}.interpolant) {
  AlignerConfig c;
  c.interpolant = interpolant;
  c.node_count = kNodes;
  c.sample_rate_hz = rate_hz;
  c.epoch_rate_hz = rate_hz;
  return c;
}

// range(0): sample rate in Hz; range(1): 0 linear, 1 cubic interpolation (both with the
// alignment uncertainty). Each iteration aligns the whole recording with a fresh aligner
// (built outside the timing), polling after every sample.
void BM_Align(benchmark::State& state) {
  const auto rate = static_cast<double>(state.range(0));
  const Interpolant interpolant = state.range(1) == 0 ? Interpolant::kLinear : Interpolant::kCubic;
  const std::vector<NodeSample> samples = bus_samples(rate, rate >= 1000.0 ? 30.0 : 120.0);
  double sink = 0.0;
  std::size_t epochs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    EpochAligner aligner(config_for(rate, interpolant));
    state.ResumeTiming();
    for (const NodeSample& s : samples) {
      aligner.push(s);
      epochs += aligner.poll(s.host_time_ns, [&](const AlignedEpoch& e) { sink += e.nodes[0].specific_force_mps2; });
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));
  state.counters["epochs_per_iteration"] = static_cast<double>(epochs) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Align)
    ->ArgNames({"rate_hz", "cubic"})
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Unit(benchmark::kMillisecond);

// The same recording as encoded CAN frames: SampleDecoder::decode, then push + poll.
void BM_DecodeAlign(benchmark::State& state) {
  const auto rate = static_cast<double>(state.range(0));
  const NodeIdMap map;
  std::vector<ReceivedFrame> frames;
  for (const NodeSample& s : bus_samples(rate, rate >= 1000.0 ? 30.0 : 120.0)) {
    frames.push_back(ReceivedFrame{rimu::drivers::encode_sample(s, map), s.host_time_ns, 0});
  }
  double sink = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    EpochAligner aligner(config_for(rate));
    rimu::drivers::SampleDecoder decoder{map};
    state.ResumeTiming();
    for (const ReceivedFrame& f : frames) {
      if (const auto s = decoder.decode(f)) {
        aligner.push(*s);
        aligner.poll(f.host_time_ns, [&](const AlignedEpoch& e) { sink += e.nodes[0].specific_force_mps2; });
      }
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_DecodeAlign)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
