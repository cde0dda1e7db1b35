// rimud's own costs (docs/performance.md, "## rimud"):
//   PipelineReceive       frames/s through Pipeline::receive: decode, route, align, health
//                         engine; what a replay at --speed max does per frame, file aside.
//   PipelineReceiveJson   the same with a HEALTH object built every epoch (a client connected).
//   ReplayCore            candump text -> CandumpReader -> VirtualSource -> pipeline.
//   HealthObject          one HEALTH object built and serialised.
//   LiveVirtualSocketpair 7 nodes at 1 kHz in real time over a socketpair into a VirtualSource
//                         in an io_context, a real health socket with or without a watcher:
//                         the io thread's CPU share and frame-receipt-to-push latency; and
//                         with a scraper fetching /metrics from the same loop at 10 Hz.
//   MetricsRender         one /metrics page rendered (OpenMetrics) from the sample's pipeline.
#include <benchmark/benchmark.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/app/health_outputs.hpp"
#include "daemon/app/health_service.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/json/health_json.hpp"
#include "daemon/metrics/metrics_server.hpp"
#include "daemon/metrics/metrics_text.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "replay/virtual_source.hpp"
#include "replay/candump/candump_reader.hpp"

namespace {

using rimu::daemon::DaemonConfig;
using rimu::daemon::EpochReport;
using rimu::daemon::Pipeline;
using rimu::drivers::ReceivedFrame;

std::vector<ReceivedFrame> sample_frames() {
  std::vector<ReceivedFrame> frames;
  rimu::replay::CandumpReader reader(std::string(RIMUD_SAMPLE_LOG));
  rimu::replay::CandumpRecord rec;
  while (reader.next(rec)) frames.push_back(ReceivedFrame{rec.frame, rec.time_ns, 0});
  return frames;
}

const std::vector<ReceivedFrame>& frames() {
  static const std::vector<ReceivedFrame> f = sample_frames();
  return f;
}

void BM_PipelineReceive(benchmark::State& state) {
  const DaemonConfig config = rimu::daemon::embedded_default_config();
  const bool build_json = state.range(0) != 0;
  std::size_t total = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto pipeline = std::make_unique<Pipeline>(config);
    std::size_t sink = 0;
    pipeline->set_epoch_listener([&](const EpochReport& r) {
      sink += r.changed ? 1 : 0;
      if (build_json) sink += rimu::daemon::health_object(*pipeline).size();
    });
    state.ResumeTiming();
    for (const ReceivedFrame& f : frames()) pipeline->receive(f);
    benchmark::DoNotOptimize(sink);
    total += frames().size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(total));
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PipelineReceive)->Arg(0)->ArgName("json_every_epoch")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PipelineReceive)->Arg(1)->ArgName("json_every_epoch")->Unit(benchmark::kMillisecond);

void BM_ReplayCore(benchmark::State& state) {
  std::ifstream in(RIMUD_SAMPLE_LOG);
  std::stringstream text;
  text << in.rdbuf();
  const std::string log = text.str();
  const DaemonConfig config = rimu::daemon::embedded_default_config();
  std::size_t total = 0;
  for (auto _ : state) {
    state.PauseTiming();
    boost::asio::io_context io;
    auto pipeline = std::make_unique<Pipeline>(config);
    rimu::replay::VirtualSource source(io, "can0", 0);
    source.on_frame([&](const ReceivedFrame& f) { pipeline->receive(f); });
    source.start();
    std::istringstream stream(log);
    state.ResumeTiming();
    rimu::replay::CandumpReader reader(stream, "sample");
    rimu::replay::CandumpRecord rec;
    while (reader.next(rec)) source.inject(rec.frame, rec.time_ns);
    total += reader.counts().frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayCore)->Unit(benchmark::kMillisecond);

void BM_HealthObject(benchmark::State& state) {
  Pipeline pipeline(rimu::daemon::embedded_default_config());
  for (const ReceivedFrame& f : frames()) pipeline.receive(f);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = rimu::daemon::health_object(pipeline).dump();
    bytes += text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_HealthObject)->Unit(benchmark::kMicrosecond);

void BM_MetricsRender(benchmark::State& state) {
  Pipeline pipeline(rimu::daemon::embedded_default_config());
  for (const ReceivedFrame& f : frames()) pipeline.receive(f);
  std::string page;
  for (auto _ : state) {
    rimu::daemon::metrics::render(pipeline, {"bench"}, {}, rimu::daemon::metrics::TextFormat::openmetrics, page);
    benchmark::DoNotOptimize(page.data());
  }
  state.counters["bytes"] = static_cast<double>(page.size());
}
BENCHMARK(BM_MetricsRender)->Unit(benchmark::kMicrosecond);

// GET /metrics every period until stop, as Prometheus does (one connection per scrape here,
// which costs the server an accept more than a keep-alive scraper would).
std::uint64_t scrape_until(std::uint16_t port, std::chrono::milliseconds period, const std::atomic<bool>& stop) {
  std::uint64_t pages = 0;
  auto next = std::chrono::steady_clock::now();
  while (!stop) {
    next += period;
    std::this_thread::sleep_until(next);
    const int c = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(c, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      const char req[] = "GET /metrics HTTP/1.1\r\nAccept: application/openmetrics-text\r\n\r\n";
      (void)::write(c, req, sizeof(req) - 1);
      char buf[65536];
      std::size_t got = 0;
      for (ssize_t n = 0; (n = ::read(c, buf, sizeof(buf))) > 0;) got += static_cast<std::size_t>(n);
      pages += got > 0 ? 1 : 0;
    }
    ::close(c);
  }
  return pages;
}

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// 7 nodes on the cone, gravity along z plus noise, each sampling every millisecond from its
// own phase, written as VirtualRecords stamped with CLOCK_REALTIME when they are written (the
// kernel's receive timestamp, in effect).
void feed_nodes(int fd, double seconds, std::atomic<bool>& stop) {
  const rimu::drivers::NodeIdMap map;
  const rimu::fdi::Geometry cone = rimu::fdi::Geometry::cone();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const auto start = std::chrono::steady_clock::now();
  const auto ticks = static_cast<int>(seconds * 1000.0);
  std::vector<rimu::replay::VirtualRecord> batch;
  for (int tick = 0; tick < ticks && !stop; ++tick) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(1000 * tick));
    batch.clear();
    for (int k = 1; k <= 7; ++k) {
      rimu::drivers::NodeSample s;
      s.node = k;
      s.node_time_us = static_cast<std::uint32_t>(100'000 * k + 1000 * tick);
      s.counter = static_cast<std::uint8_t>(tick);
      s.has_value = true;
      s.specific_force_mps2 = 9.80665 * cone.axis(k - 1).z() + noise(rng);
      batch.push_back(rimu::replay::to_virtual_record(rimu::drivers::encode_sample(s, map), realtime_ns()));
    }
    const auto bytes = static_cast<std::size_t>(batch.size() * rimu::replay::kVirtualRecordSize);
    if (::write(fd, batch.data(), bytes) != static_cast<ssize_t>(bytes)) return;
  }
}

void BM_LiveVirtualSocketpair(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  const bool with_watcher = state.range(1) != 0;
  const std::int64_t scrape_hz = state.range(2);
  DaemonConfig config = rimu::daemon::load_config_text("[imu]\nsample_rate_hz = 1000\n", "bench");
  for (auto _ : state) {
    boost::asio::io_context io;
    Pipeline pipeline(config);
    rimu::daemon::HealthOutputs outputs(pipeline);
    rimu::daemon::PipelineHealthService service(pipeline, nullptr);
    char dir[] = "/tmp/rimud-bench.XXXXXX";
    if (::mkdtemp(dir) == nullptr) {
      state.SkipWithError("mkdtemp");
      return;
    }
    rimu::daemon::HealthServerSettings settings;
    settings.unix_path = std::string(dir) + "/rimud.sock";
    rimu::daemon::HealthServer server(io, settings, service);
    server.start();
    outputs.publish_to(&server);
    rimu::daemon::metrics::MetricsServer metrics(
        io, {},
        [&](rimu::daemon::metrics::TextFormat f, const rimu::daemon::metrics::EndpointCounters& c, std::string& page) {
          rimu::daemon::metrics::render(pipeline, {"bench"}, c, f, page);
        });
    metrics.start();
    std::int64_t trigger_ns = 0;
    pipeline.set_epoch_listener([&](const EpochReport& r) {
      outputs.on_epoch(r);
      pipeline.record_push_latency(realtime_ns() - trigger_ns);
    });
    int fds[2];
    ::socketpair(AF_UNIX, SOCK_STREAM, 0, fds);
    rimu::replay::VirtualSource source(io, "can0", 0);
    source.on_frame([&](const ReceivedFrame& f) {
      trigger_ns = f.host_time_ns;
      pipeline.receive(f);
    });
    source.attach_stream(fds[0]);
    source.start();
    source.on_status([&](const std::string&, const rimu::drivers::SourceStatus& s) {
      if (s.state == rimu::drivers::SourceState::down) {
        server.stop();
        metrics.stop();
        io.stop();
      }
    });
    // A watcher, as `rimuctl watch` would be, reading everything it is sent.
    std::atomic<bool> stop{false};
    std::thread watcher([&] {
      if (!with_watcher) return;
      const int c = ::socket(AF_UNIX, SOCK_STREAM, 0);
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", settings.unix_path.c_str());
      if (::connect(c, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) return;
      const char req[] = "?WATCH={\"enable\":true};\n";
      (void)::write(c, req, sizeof(req) - 1);
      char buf[65536];
      while (::read(c, buf, sizeof(buf)) > 0) {
      }
      ::close(c);
    });
    std::uint64_t scrapes = 0;
    std::thread scraper([&] {
      if (scrape_hz > 0) scrapes = scrape_until(metrics.port(), std::chrono::milliseconds(1000 / scrape_hz), stop);
    });
    std::thread feeder([&] {
      feed_nodes(fds[1], seconds, stop);
      ::close(fds[1]);
    });
    const double cpu0 = thread_cpu_s();
    const auto wall0 = std::chrono::steady_clock::now();
    io.run();
    const double cpu = thread_cpu_s() - cpu0;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    stop = true;
    feeder.join();
    watcher.join();
    scraper.join();
    ::unlink(settings.unix_path.c_str());
    ::rmdir(dir);
    state.SetIterationTime(wall);
    state.counters["cpu_percent"] = 100.0 * cpu / wall;
    state.counters["epochs"] = static_cast<double>(pipeline.epochs());
    state.counters["scrapes"] = static_cast<double>(scrapes);
    state.counters["push_p50_us"] = static_cast<double>(pipeline.push_latency().quantile_ns(0.5)) / 1000.0;
    state.counters["push_p99_us"] = static_cast<double>(pipeline.push_latency().quantile_ns(0.99)) / 1000.0;
    state.counters["push_max_us"] = static_cast<double>(pipeline.push_latency().max_ns()) / 1000.0;
    state.counters["wait_p50_us"] = static_cast<double>(pipeline.alignment_wait().quantile_ns(0.5)) / 1000.0;
    state.counters["wait_p99_us"] = static_cast<double>(pipeline.alignment_wait().quantile_ns(0.99)) / 1000.0;
  }
}
BENCHMARK(BM_LiveVirtualSocketpair)
    ->Args({10, 0, 0})
    ->Args({10, 1, 0})
    ->Args({10, 0, 10})
    ->ArgNames({"seconds", "watcher", "scrape_hz"})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
