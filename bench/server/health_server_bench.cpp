// What the health socket costs the daemon's one thread: a HEALTH push fanned out to N
// watchers over real Unix sockets, one ?HEALTH round trip, and request parsing. Single
// threaded: the io_context is polled here and the clients drained here, so the figure is
// server work plus the clients' recv, with no scheduler noise from handoffs.
#include <benchmark/benchmark.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "daemon/server/health_server.hpp"
#include "daemon/server/request_line.hpp"

namespace rimu::daemon {
namespace {

nlohmann::json sample_health(std::uint64_t epoch) {
  nlohmann::json sensors = nlohmann::json::array();
  for (int id = 1; id <= 7; ++id) {
    sensors.push_back({{"id", id},
                       {"state", "ok"},
                       {"reason", "none"},
                       {"since", "2025-12-06T05:46:40.123456Z"},
                       {"fault_estimate", 0.0},
                       {"confidence", 1.0},
                       {"in_use", true},
                       {"isolations", 0}});
  }
  return {
      {"class", "HEALTH"},
      {"time", "2025-12-06T05:46:40.123456Z"},
      {"epoch", epoch},
      {"method", "sequential"},
      {"sensors", sensors},
      {"fault",
       {{"capability", "single_and_double"},
        {"not_isolable", false},
        {"last_class", "none"},
        {"isolated_now", nlohmann::json::array()},
        {"isolations", 0}}},
      {"specific_force", {0.01, -0.02, 9.81}},
      {"specific_force_sigma", {0.001, 0.001, 0.001}},
      {"bus", {{"state", "ok"}, {"sources", {{{"name", "can0"}, {"state", "up"}, {"level", "ok"}, {"error", ""}}}}}}};
}

class FixedProvider final : public HealthProvider {
 public:
  nlohmann::json health() override { return sample_health(1); }
  nlohmann::json stats() override { return {{"class", "STATS"}}; }
  nlohmann::json config() override { return {{"class", "CONFIG"}}; }
  ResetOutcome reset(int, const PeerCredentials&) override { return {false, "not in a benchmark"}; }
};

int connect_client(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) std::abort();
  return fd;
}

// Polls the server and drains the clients until each has received `lines` more lines.
void drain(boost::asio::io_context& io, const std::vector<int>& clients, std::vector<int>& pending_lines) {
  char buffer[65536];
  for (bool waiting = true; waiting;) {
    io.poll();
    waiting = false;
    for (std::size_t i = 0; i < clients.size(); ++i) {
      if (pending_lines[i] == 0) continue;
      const ssize_t n = recv(clients[i], buffer, sizeof(buffer), 0);
      if (n > 0) {
        for (ssize_t k = 0; k < n; ++k) pending_lines[i] -= buffer[k] == '\n' ? 1 : 0;
      }
      if (pending_lines[i] > 0) waiting = true;
    }
  }
}

struct Rig {
  explicit Rig(std::size_t watchers) {
    char dir[] = "/tmp/rimud-bench-XXXXXX";
    if (mkdtemp(dir) == nullptr) std::abort();
    dir_ = dir;
    HealthServerSettings settings;
    settings.unix_path = dir_ + "/rimud.sock";
    settings.max_clients = 512;
    server.emplace(io, settings, provider);
    server->start();
    std::vector<int> pending;
    for (std::size_t i = 0; i < watchers; ++i) {
      clients.push_back(connect_client(settings.unix_path));
      const std::string watch = "?WATCH={\"enable\":true}\n";
      if (send(clients.back(), watch.data(), watch.size(), 0) < 0) std::abort();
      pending.push_back(3);  // VERSION, WATCH, HEALTH
    }
    drain(io, clients, pending);
  }
  // io.poll() throwing here ends the benchmark, as the constructor's aborts do.
  ~Rig() {  // NOLINT(bugprone-exception-escape)
    for (int fd : clients) close(fd);
    server.reset();
    io.poll();
    rmdir(dir_.c_str());
  }
  boost::asio::io_context io;
  FixedProvider provider;
  std::optional<HealthServer> server;
  std::vector<int> clients;
  std::string dir_;
};

void BM_PublishToWatchers(benchmark::State& state) {
  Rig rig(static_cast<std::size_t>(state.range(0)));
  const nlohmann::json health = sample_health(42);
  std::vector<int> pending(rig.clients.size());
  std::uint64_t epoch = 0;
  for (auto _ : state) {
    rig.server->publish(health, true, ++epoch);
    std::fill(pending.begin(), pending.end(), 1);
    drain(rig.io, rig.clients, pending);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_PublishToWatchers)->Arg(1)->Arg(16)->Arg(256);

// The per-epoch cost when nobody watches: publish must not even serialise.
void BM_PublishNoWatchers(benchmark::State& state) {
  Rig rig(0);
  const nlohmann::json health = sample_health(42);
  std::uint64_t epoch = 0;
  for (auto _ : state) rig.server->publish(health, true, ++epoch);
}
BENCHMARK(BM_PublishNoWatchers);

void BM_HealthRoundTrip(benchmark::State& state) {
  Rig rig(0);
  rig.clients.push_back(connect_client(rig.server ? rig.dir_ + "/rimud.sock" : ""));
  std::vector<int> pending{1};
  drain(rig.io, rig.clients, pending);  // VERSION
  const std::string request = "?HEALTH;\n";
  for (auto _ : state) {
    if (send(rig.clients[0], request.data(), request.size(), 0) < 0) std::abort();
    pending[0] = 1;
    drain(rig.io, rig.clients, pending);
  }
}
BENCHMARK(BM_HealthRoundTrip);

void BM_ParseWatchRequest(benchmark::State& state) {
  const std::string line = R"(?WATCH={"enable":true,"epochs":10};)";
  for (auto _ : state) benchmark::DoNotOptimize(parse_request_line(line));
}
BENCHMARK(BM_ParseWatchRequest);

}  // namespace
}  // namespace rimu::daemon

BENCHMARK_MAIN();
