// rimu-sim's throughput: frames generated (and written) per second for the issue's target
// case, seven nodes at 1 kHz (target: >= 2 M frames/s, a 1-hour log of 25.2 M frames in
// <= 15 s). The whole-process figure and the peak RSS of a 1-hour run come from
// bench/sim/long_run.sh.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <ostream>
#include <streambuf>
#include <string>

#include "replay/candump/candump_writer.hpp"
#include "tools/sim/output_file.hpp"
#include "tools/sim/recorder.hpp"
#include "tools/sim/scenario_file.hpp"
#include "tools/sim/simulation.hpp"

namespace {

using namespace rimu::sim;

// 60 s of the target case: 420,000 frames per iteration.
constexpr const char* kSevenNodesOneKilohertz = R"([scenario]
duration_s = 60
rate_hz = 1000
seed = 1
[sensors]
bias_walk_mps2_per_sqrt_s = 0.0002
)";

// The same with the busiest options on: manoeuvres, faults, drops, a latency tail, background
// traffic and error frames.
constexpr const char* kBusyBus = R"([scenario]
duration_s = 60
rate_hz = 1000
seed = 1
[motion]
kind = "sinusoids"
[[motion.sinusoid]]
axis = "x"
amplitude_mps2 = 2
frequency_hz = 0.5
[[motion.sinusoid]]
axis = "z"
amplitude_mps2 = 1
frequency_hz = 1.5
[bus]
drop_rate = 0.001
tail_probability = 0.01
[bus.background]
standard_hz = 200
extended_hz = 100
fd_hz = 50
[[bus.event]]
at_s = 10
kind = "error_passive"
[[fault]]
node = 2
kind = "bias"
onset_s = 5
magnitude_mps2 = 0.1
[[fault]]
node = 5
kind = "noise"
onset_s = 20
noise_factor = 5
)";

// Counts bytes and throws them away: the writer's cost without the disk's.
class DiscardingBuffer : public std::streambuf {
 public:
  std::uint64_t bytes() const { return bytes_; }

 protected:
  std::streamsize xsputn(const char*, std::streamsize n) override {
    bytes_ += static_cast<std::uint64_t>(n);
    return n;
  }
  int_type overflow(int_type c) override {
    ++bytes_;
    return c;
  }

 private:
  std::uint64_t bytes_ = 0;
};

void report(benchmark::State& state, std::uint64_t frames, std::uint64_t bytes) {
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  if (bytes > 0)
    state.counters["bytes/s"] = benchmark::Counter(static_cast<double>(bytes), benchmark::Counter::kIsRate);
}

void BM_Simulate(benchmark::State& state, const char* text) {
  const Scenario scenario = parse_scenario(text, "bench.toml");
  std::uint64_t frames = 0;
  for (auto _ : state) {
    Simulation sim(scenario, 1);
    SimulatedFrame f;
    while (sim.next(f)) benchmark::DoNotOptimize(f.received.host_time_ns);
    frames += sim.counts().frames;
  }
  report(state, frames, 0);
}
BENCHMARK_CAPTURE(BM_Simulate, seven_nodes_1khz, kSevenNodesOneKilohertz)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, busy_bus, kBusyBus)->Unit(benchmark::kMillisecond);

void BM_SimulateToCandump(benchmark::State& state, const char* text) {
  const Scenario scenario = parse_scenario(text, "bench.toml");
  std::uint64_t frames = 0;
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    DiscardingBuffer sink;
    std::ostream out(&sink);
    rimu::replay::CandumpWriter writer(out);
    Simulation sim(scenario, 1);
    RecorderSinks sinks;
    sinks.candump = &writer;
    frames += record(sim, sinks).candump_lines;
    bytes += sink.bytes();
  }
  report(state, frames, bytes);
}
BENCHMARK_CAPTURE(BM_SimulateToCandump, seven_nodes_1khz, kSevenNodesOneKilohertz)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateToCandump, busy_bus, kBusyBus)->Unit(benchmark::kMillisecond);

// Through OutputFile to a real file (page cache; the disk's speed is the machine's business).
void BM_SimulateToCandumpFile(benchmark::State& state) {
  const Scenario scenario = parse_scenario(kSevenNodesOneKilohertz, "bench.toml");
  const std::string path = "/tmp/rimu_sim_bench_" + std::to_string(::getpid()) + ".log";
  std::uint64_t frames = 0;
  for (auto _ : state) {
    OutputFile file(path);
    rimu::replay::CandumpWriter writer(file.stream());
    Simulation sim(scenario, 1);
    RecorderSinks sinks;
    sinks.candump = &writer;
    frames += record(sim, sinks).candump_lines;
    file.commit();
  }
  std::remove(path.c_str());
  report(state, frames, 0);
}
BENCHMARK(BM_SimulateToCandumpFile)->Unit(benchmark::kMillisecond);

void BM_SimulateToCandumpAndSlcan(benchmark::State& state) {
  const Scenario scenario = parse_scenario(kSevenNodesOneKilohertz, "bench.toml");
  std::uint64_t frames = 0;
  for (auto _ : state) {
    DiscardingBuffer log_sink;
    DiscardingBuffer slcan_sink;
    std::ostream log(&log_sink);
    std::ostream slcan(&slcan_sink);
    rimu::replay::CandumpWriter writer(log);
    Simulation sim(scenario, 1);
    RecorderSinks sinks;
    sinks.candump = &writer;
    sinks.slcan = &slcan;
    sinks.slcan_timestamps = true;
    frames += record(sim, sinks).candump_lines;
  }
  report(state, frames, 0);
}
BENCHMARK(BM_SimulateToCandumpAndSlcan)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
