// Throughput of the transport's hot paths: sample decoding (frames/s), the candump reader
// (lines/s from an in-memory buffer) and the slcan parser (frames/s and bytes/s).
#include <benchmark/benchmark.h>

#include <sstream>
#include <string>
#include <vector>

#include "drivers/transport/sample_codec.hpp"
#include "drivers/transport/sample_router.hpp"
#include "drivers/transport/slcan_encoder.hpp"
#include "drivers/transport/slcan_parser.hpp"
#include "replay/candump/candump_reader.hpp"
#include "replay/candump/candump_writer.hpp"

namespace {

using rimu::drivers::CanFrame;
using rimu::drivers::NodeIdMap;
using rimu::drivers::NodeSample;
using rimu::drivers::ReceivedFrame;

constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;
constexpr std::int64_t kEpoch_ns = 10'000'000;  // 100 Hz

// Seven nodes at 100 Hz, as the bus carries them.
std::vector<ReceivedFrame> bus_traffic(std::size_t count) {
  const NodeIdMap map;
  std::vector<ReceivedFrame> frames;
  frames.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    NodeSample s;
    s.node = 1 + static_cast<int>(i % 7);
    s.has_value = true;
    s.specific_force_mps2 = -9.80665 + 0.001 * static_cast<double>(i % 1000);
    s.node_time_us = static_cast<std::uint32_t>((i / 7) * 10'000 % (1U << 24));
    s.counter = static_cast<std::uint8_t>((i / 7) % 16);
    frames.push_back(ReceivedFrame{rimu::drivers::encode_sample(s, map),
                                   kStart_ns + static_cast<std::int64_t>(i / 7) * kEpoch_ns, 0});
  }
  return frames;
}

void BM_SampleDecode(benchmark::State& state) {
  const std::vector<ReceivedFrame> frames = bus_traffic(4096);
  rimu::drivers::SampleDecoder decoder{NodeIdMap{}};
  double sink = 0.0;
  for (auto _ : state) {
    for (const ReceivedFrame& f : frames) {
      const auto s = decoder.decode(f);
      sink += s->specific_force_mps2;
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_SampleDecode);

void BM_SampleRoute(benchmark::State& state) {
  const std::vector<ReceivedFrame> frames = bus_traffic(4096);
  double sink = 0.0;
  rimu::drivers::SampleRouter router(NodeIdMap{}, rimu::drivers::NodeSourceSelection::all_on("can0", 7), {"can0"},
                                     [&](const NodeSample& s) { sink += s.specific_force_mps2; });
  for (auto _ : state) {
    for (const ReceivedFrame& f : frames) router.route(f);
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_SampleRoute);

std::string candump_log(std::size_t lines) {
  std::ostringstream out;
  rimu::replay::CandumpWriter writer(out);
  for (const ReceivedFrame& f : bus_traffic(lines)) writer.write(f.host_time_ns, "can0", f.frame);
  return out.str();
}

void BM_CandumpReader(benchmark::State& state) {
  const std::string log = candump_log(100'000);
  std::uint64_t frames = 0;
  for (auto _ : state) {
    std::istringstream in(log);
    rimu::replay::CandumpReader reader(in);
    rimu::replay::CandumpRecord r;
    while (reader.next(r)) benchmark::DoNotOptimize(r.frame.data[0]);
    frames += reader.counts().frames;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(log.size()));
}
BENCHMARK(BM_CandumpReader)->Unit(benchmark::kMillisecond);

void BM_CandumpLineParse(benchmark::State& state) {
  const std::string line = "(1700000000.123456) can0 101#0A1B2C3D4E5F6001";
  for (auto _ : state) {
    const auto parsed = rimu::replay::parse_candump_line(line);
    benchmark::DoNotOptimize(parsed.frame.data[7]);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CandumpLineParse);

void BM_SlcanParser(benchmark::State& state) {
  std::string stream;
  std::size_t frame_count = 0;
  for (const ReceivedFrame& f : bus_traffic(10'000)) {
    stream += rimu::drivers::encode_slcan(f.frame, static_cast<std::uint16_t>(frame_count % 60000));
    ++frame_count;
  }
  const auto bytes = std::as_bytes(std::span<const char>(stream.data(), stream.size()));
  std::uint64_t frames = 0;
  for (auto _ : state) {
    rimu::drivers::SlcanParser parser;
    // 64-byte chunks, about what a USB serial read returns at 1 Mbit/s CAN load.
    for (std::size_t off = 0; off < bytes.size(); off += 64) {
      parser.feed(bytes.subspan(off, std::min<std::size_t>(64, bytes.size() - off)),
                  [&](const rimu::drivers::SlcanFrame& f) { benchmark::DoNotOptimize(f.frame.data[0]); });
    }
    frames += parser.counters().frames;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_SlcanParser)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
