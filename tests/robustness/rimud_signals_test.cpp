// The real rimud, live, under two things that come from outside as signals: a file-size
// limit (systemd's LimitFSIZE=, `ulimit -f`), under which the kernel sends SIGXFSZ to a
// process that writes past it, and SIGHUP after the configuration file was edited
// (docs/robustness.md, rows "a full disk under the recorder" and "a config that changes
// under SIGHUP", what a reload applies); and what it listens on (issue 8, Security: no network listener unless
// configured, the TCP option on loopback only). The bus is a `kind = "virtual"` FIFO source (no vcan on this machine),
// written in real time with seven nodes' sample frames stamped by the host clock.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <netinet/in.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "replay/virtual_source.hpp"
#include "tests/daemon/live_rimud_rig.hpp"
#include "tests/daemon/rimud_process.hpp"
#include "tests/robustness/node_traffic.hpp"

namespace rimu::robustness {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Seven nodes' sample frames at 100 Hz into the rig's bus until stop.
void feed_seven_nodes(int writer, const std::atomic<bool>& stop) {
  NodeTraffic traffic(7, 100.0);
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t r = 0; !stop; ++r) {
    std::this_thread::sleep_until(start + r * 10ms);
    for (const drivers::ReceivedFrame& f : traffic.round(r)) {
      const replay::VirtualRecord rec = replay::to_virtual_record(f.frame, realtime_ns());
      if (::write(writer, rec.data(), rec.size()) != static_cast<ssize_t>(rec.size())) return;
    }
  }
}

// The shared live rig, fed with seven nodes from the start.
class SevenNodeRimud : public test::LiveRimud {
 public:
  SevenNodeRimud(const std::string& stem, test::LiveRimudOptions options) : test::LiveRimud(stem, std::move(options)) {
    start_feeding(feed_seven_nodes);
  }
  explicit SevenNodeRimud(const std::string& stem, const std::string& extra_config = "")
      : SevenNodeRimud(stem, test::LiveRimudOptions{extra_config, 0, {}, test::RunningProcess::Stderr::file}) {}
};

// The epoch of the first HEALTH reply past `after` (the pipeline goes on); if none comes in
// 10 s, the last one seen (-1: no HEALTH at all).
int epoch_after(test::LineClient& client, int after) {
  int epoch = -1;
  test::wait_until([&] {
    const json health = test::LiveRimud::ask(client, "?HEALTH;", "HEALTH");
    epoch = health.value("class", "") == "HEALTH" ? health["epoch"].get<int>() : -1;
    return epoch > after;
  });
  return epoch;
}

bool alive(int pid) { return ::kill(pid, 0) == 0; }

// Before rimud ignored SIGXFSZ, the first recorder write past the limit killed it.
TEST(RimudSignals, AFileSizeLimitFailsRecorderWritesAsEfbigAndTheDaemonRunsOn) {
  constexpr std::size_t kLimitBytes = std::size_t{64} * 1024;
  test::LiveRimudOptions options;
  options.extra_config =
      "[recorder]\nenabled = true\nframes_path = \"@DIR@/frames.log\"\njournal_path = \"\"\nflush_interval_ms = 100\n";
  options.file_size_limit_bytes = kLimitBytes;
  SevenNodeRimud rig("rimud-fsize", options);
  test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  // 700 frames/s of about 45-byte lines: the limit is reached in about 2 s (polled for up to
  // 30 s: a loaded machine records more slowly).
  json stats;
  bool failing = false;
  for (int i = 0; i < 120 && !failing; ++i) {
    std::this_thread::sleep_for(250ms);
    ASSERT_TRUE(alive(rig.daemon().pid())) << "rimud died under the file-size limit\n" << rig.daemon().err();
    stats = test::LiveRimud::ask(client, "?STATS;", "STATS");
    ASSERT_EQ(stats.value("class", ""), "STATS") << rig.daemon().err();
    failing = stats["recorder"]["frames_file"]["write_errors"].get<std::uint64_t>() > 0;
  }
  ASSERT_TRUE(failing) << stats.dump(2);
  const json& file = stats["recorder"]["frames_file"];
  EXPECT_NE(file["error"].get<std::string>().find("File too large"), std::string::npos) << file.dump();
  EXPECT_GT(file["bytes_dropped"].get<std::uint64_t>(), 0U) << file.dump();
  EXPECT_LE(file["bytes_written"].get<std::uint64_t>(), kLimitBytes) << file.dump();
  struct stat st {};
  ASSERT_EQ(::stat((rig.dir() + "/frames.log").c_str(), &st), 0);
  EXPECT_LE(static_cast<std::size_t>(st.st_size), kLimitBytes);
  EXPECT_GT(static_cast<std::size_t>(st.st_size), kLimitBytes / 2);
  // Nothing else is lost: the pipeline goes on with every node and the socket answers.
  const int epoch_at_failure = epoch_after(client, -1);
  const json health = test::LiveRimud::ask(client, "?HEALTH;", "HEALTH");
  ASSERT_EQ(health.value("class", ""), "HEALTH");
  EXPECT_GT(epoch_after(client, epoch_at_failure), epoch_at_failure) << "epochs stopped after the write errors";
  EXPECT_GT(health["epoch"].get<int>(), 100);
  for (const json& s : health["sensors"]) EXPECT_EQ(s["state"], "ok") << health.dump();
  rig.stop_feeding();
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
}

// A datagram socket standing in for systemd's NOTIFY_SOCKET: the STATUS= lines rimud sends.
class NotifyListener {
 public:
  explicit NotifyListener(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path.copy(addr.sun_path, sizeof addr.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  }
  ~NotifyListener() { ::close(fd_); }
  NotifyListener(const NotifyListener&) = delete;
  NotifyListener& operator=(const NotifyListener&) = delete;
  // Everything received so far, datagrams separated by newlines.
  std::string drain() {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      received_.append(buf, static_cast<std::size_t>(n));
      received_ += '\n';
    }
    return received_;
  }
  void clear() {
    (void)drain();
    received_.clear();
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::string received_;
};

TEST(RimudSignals, SighupReloadsTheConfigurationWhereItCanAndSaysWhy) {
  const std::string notify_dir = test::make_temp_dir("rimud-notify");
  NotifyListener notify(notify_dir + "/notify");
  test::LiveRimudOptions options;
  options.environment = {{"NOTIFY_SOCKET", notify_dir + "/notify"}};
  SevenNodeRimud rig("rimud-sighup", options);
  test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  const std::string cfg = rig.config_path();
  int last_epoch = 0;
  // After each SIGHUP the daemon serves on, epochs still coming.
  const auto still_serving = [&](const char* after) {
    const int epoch = epoch_after(client, last_epoch);
    const json health = test::LiveRimud::ask(client, "?HEALTH;", "HEALTH");
    ASSERT_EQ(health.value("class", ""), "HEALTH") << after << "\n" << rig.daemon().err();
    EXPECT_GT(epoch, last_epoch) << after << ": epochs stopped";
    last_epoch = health["epoch"].get<int>();
    EXPECT_EQ(health["sensors"].size(), 7U) << after;
  };
  // Each reload is RELOADING=1 with MONOTONIC_USEC=, then READY=1 with the outcome in STATUS=.
  const auto notified = [&](const std::string& status_part) {
    std::string seen;
    const bool ok = test::wait_until([&] {
      seen = notify.drain();
      const auto reloading = seen.rfind("RELOADING=1\nMONOTONIC_USEC=");
      const auto ready = seen.rfind("READY=1\nSTATUS=");
      return reloading != std::string::npos && ready != std::string::npos && ready > reloading &&
             seen.find(status_part, ready) != std::string::npos;
    });
    EXPECT_TRUE(ok) << "wanted RELOADING=1, MONOTONIC_USEC=, then READY=1 and STATUS= with '" << status_part
                    << "'; datagrams:\n"
                    << seen;
    notify.clear();
  };
  ASSERT_TRUE(rig.daemon().stderr_shows("rimud: running (")) << rig.daemon().err();
  still_serving("start");
  notify.clear();

  // 1. Touched but not changed (a comment and white space do not change the effective one).
  std::size_t from = rig.daemon().err().size();
  test::write_file(cfg, "# edited, same settings\n" + rig.base_config() + "\n\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.daemon().stderr_shows("rimud: reload: " + cfg + " unchanged", from)) << rig.daemon().err();
  notified("reload: " + cfg + " unchanged");
  still_serving("unchanged");

  // 2. Changed and valid, but only a restart applies it: named, nothing applied.
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[alignment]\nlatency_budget_us = 30000\n[fdi]\npersistence_k = 4\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.daemon().stderr_shows("rimud: reload: " + cfg +
                                            " is valid but changes alignment.latency_budget_us, which only a restart "
                                            "applies; running configuration kept (nothing applied)",
                                        from))
      << rig.daemon().err();
  notified("reload refused: " + cfg + " is valid but changes alignment.latency_budget_us");
  still_serving("restart-only change");
  json config = test::LiveRimud::ask(client, "?CONFIG;", "CONFIG");
  EXPECT_EQ(config["alignment"]["latency_budget_us"], 20000) << config.dump();
  EXPECT_EQ(config["fdi"]["persistence_k"], 3) << "half-applied: " << config.dump();

  // 3. A change a reload applies: the detector and its persistence, at once, in CONFIG and
  // HEALTH, without a restart (the same process answers on the same connection).
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[fdi]\ndetector = \"modified-epsa\"\npersistence_k = 4\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.daemon().stderr_shows("rimud: reload: " + cfg + ": applied fdi.detector, fdi.persistence_k", from))
      << rig.daemon().err();
  notified("reload: " + cfg + ": applied fdi.detector, fdi.persistence_k");
  still_serving("applied");
  config = test::LiveRimud::ask(client, "?CONFIG;", "CONFIG");
  EXPECT_EQ(config["fdi"]["persistence_k"], 4) << config.dump();
  EXPECT_EQ(config["fdi"]["detector"], "modified-epsa") << config.dump();
  const json health = test::LiveRimud::ask(client, "?HEALTH;", "HEALTH");
  EXPECT_EQ(health["detector"], "modified-epsa") << health.dump();
  EXPECT_EQ(health["method"], "modified-epsa") << health.dump();
  // A few epochs in, the clocks may still be settling: not judged is fine, blamed is not.
  for (const json& sensor : health["sensors"])
    EXPECT_TRUE(sensor["state"] == "ok" || sensor["state"] == "settling") << health.dump();

  // 4. Not valid, in a way only the health engine used to see: refused, naming the key and
  // its line; the applied configuration of step 3 stays.
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[fdi]\nflat_line_epochs = 1\n");
  const std::string line = std::to_string(std::count(rig.base_config().begin(), rig.base_config().end(), '\n') + 2);
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.daemon().stderr_shows("rimud: reload: " + cfg + " is not valid, running configuration kept: ", from))
      << rig.daemon().err();
  EXPECT_TRUE(rig.daemon().stderr_shows(cfg + ":" + line + ": fdi.flat_line_epochs:", from)) << rig.daemon().err();
  notified("reload refused: " + cfg + " is not valid");
  still_serving("invalid (engine)");
  config = test::LiveRimud::ask(client, "?CONFIG;", "CONFIG");
  EXPECT_EQ(config["fdi"]["persistence_k"], 4) << config.dump();

  // ...and a plain syntax error.
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[imu\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.daemon().stderr_shows("rimud: reload: " + cfg + " is not valid, running configuration kept: ", from))
      << rig.daemon().err();
  still_serving("invalid (syntax)");

  rig.stop_feeding();
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
  (void)std::system(("rm -rf '" + notify_dir + "'").c_str());
}

// Issue 17, "Signals": rimud whose stderr reader has gone (a wrapper, `| tee`, a restarted
// log reader). Before SIGPIPE was ignored, its first log line ("source vbus0: up", before the
// socket even listened) killed it with signal 13, which systemd counts as a clean exit.
TEST(RimudSignals, AClosedStderrPipeDoesNotEndTheDaemon) {
  test::LiveRimudOptions options;
  options.stderr_to = test::RunningProcess::Stderr::closed_pipe;
  SevenNodeRimud rig("rimud-sigpipe", options);
  test::LineClient client(rig.socket_path(), 10'000);
  ASSERT_TRUE(client.connected()) << "rimud did not come up (end signal " << rig.daemon().end_signal() << ")";
  const int first = epoch_after(client, 0);
  EXPECT_GT(first, 0);
  rig.daemon().signal(SIGHUP);  // more log lines, each an EPIPE
  EXPECT_GT(epoch_after(client, first), first) << "epochs stopped after the SIGHUP's log lines";
  rig.stop_feeding();
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0);
  EXPECT_EQ(rig.daemon().end_signal(), 0);
}

bool signal_pending(int pid, int sig) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("SigPnd:", 0) != 0 && line.rfind("ShdPnd:", 0) != 0) continue;
    const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
    if ((mask >> (sig - 1)) & 1ULL) return true;
  }
  return false;
}

// A SIGTERM while the configuration loads (made observable with a FIFO as the configuration
// file: rimud waits in its read until the test writes it) used to take the default action,
// death by SIGTERM. Held blocked until the handler exists, it is handled: a clean stop.
TEST(RimudSignals, SigtermWhileTheConfigurationLoadsEndsWithACleanExit) {
  const std::string dir = test::make_temp_dir("rimud-early-term");
  const std::string config = dir + "/rimud.toml";
  const std::string bus = dir + "/bus.fifo";
  ASSERT_EQ(::mkfifo(config.c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(bus.c_str(), 0600), 0);
  test::RunningProcess rimud({RIMUD_BINARY, "--config", config});
  int writer = -1;
  // Open once rimud is reading it (ENXIO until then), so that the signal lands mid-load.
  ASSERT_TRUE(test::wait_until([&] {
    writer = ::open(config.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    return writer >= 0 || rimud.wait(0) != -1 || rimud.end_signal() != 0;
  })) << rimud.err();
  ASSERT_GE(writer, 0) << "rimud ended before reading its configuration: " << rimud.err();
  rimud.signal(SIGTERM);
  // Taken (the process gone) or held: never a fixed sleep.
  ASSERT_TRUE(test::wait_until([&] { return signal_pending(rimud.pid(), SIGTERM) || rimud.wait(0) != -1; }));
  EXPECT_EQ(rimud.end_signal(), 0) << "rimud died of SIGTERM while loading its configuration";
  const std::string text = "[[source]]\nkind = \"virtual\"\npath = \"" + bus +
                           "\"\nname = \"vbus0\"\n[socket]\npath = \"" + dir + "/rimud.sock\"\n";
  ASSERT_EQ(::write(writer, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ::close(writer);
  EXPECT_EQ(rimud.wait(10'000), 0) << rimud.err();
  EXPECT_EQ(rimud.end_signal(), 0);
  EXPECT_NE(rimud.err().find("rimud: SIGTERM: shutting down"), std::string::npos) << rimud.err();
  (void)std::system(("rm -rf '" + dir + "'").c_str());
}

// The last HEALTH a watcher (and the journal) gets after SIGTERM is the state before the
// signal: the bus up, the nodes ok. Before, the sources were stopped first, and the last
// objects reported them down.
TEST(RimudSignals, TheFinalHealthAfterSigtermIsTheStateBeforeIt) {
  // The feed runs on through the SIGTERM (stopped, the nodes would be stale by the end): its
  // writes after rimud has gone must fail with EPIPE, not end this process.
  struct IgnoreBrokenPipes {
    IgnoreBrokenPipes() : previous(std::signal(SIGPIPE, SIG_IGN)) {}
    ~IgnoreBrokenPipes() { std::signal(SIGPIPE, previous); }
    void (*previous)(int);
  } ignore_broken_pipes;
  SevenNodeRimud rig("rimud-final",
                     "[recorder]\nenabled = true\nframes_path = \"\"\njournal_path = \"@DIR@/health.jsonl\"\n");
  test::LineClient watcher(rig.socket_path(), 10'000);
  ASSERT_TRUE(watcher.connected()) << rig.daemon().err();
  epoch_after(watcher, 0);
  // Until the nodes are ok (the clock fits need a few epochs of frames).
  ASSERT_TRUE(test::wait_until(
      [&] {
        const json h = test::LiveRimud::ask(watcher, "?HEALTH;", "HEALTH");
        return h.value("class", "") == "HEALTH" && h["sensors"][0]["state"] == "ok" &&
               h["bus"]["sources"][0]["state"] == "up";
      },
      30s))
      << rig.daemon().err();
  ASSERT_EQ(test::LiveRimud::ask(watcher, "?WATCH={\"enable\":true}", "WATCH").value("class", ""), "WATCH");
  rig.daemon().signal(SIGTERM);
  json last;
  for (std::string line = watcher.read_line(10'000); !line.empty(); line = watcher.read_line(10'000)) {
    const json j = json::parse(line);
    if (j.value("class", "") == "HEALTH") last = j;
  }
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
  ASSERT_FALSE(last.is_null()) << "no HEALTH after SIGTERM";
  EXPECT_EQ(last["bus"]["sources"][0]["state"], "up") << last.dump();
  for (int k = 0; k < 7; ++k) EXPECT_EQ(last["sensors"][k]["state"], "ok") << k << ": " << last.dump();
  const std::vector<json> journal = test::parse_json_lines(test::read_file(rig.dir() + "/health.jsonl"));
  ASSERT_FALSE(journal.empty());
  EXPECT_EQ(journal.back()["bus"]["sources"][0]["state"], "up") << journal.back().dump();
  EXPECT_EQ(journal.back()["epoch"], last["epoch"]);
}

// Every internet socket rimud holds, as "tcp 0100007F:BC46 0A" (file, local address, state)
// from /proc/net/{tcp,tcp6,udp,udp6}, matched to its descriptors by inode.
std::vector<std::string> internet_sockets_of(int pid) {
  std::set<std::string> inodes;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(fd.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  std::vector<std::string> found;
  for (const char* table : {"tcp", "tcp6", "udp", "udp6"}) {
    std::ifstream in(std::string("/proc/net/") + table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
      fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >> timeout >> inode;
      if (inodes.count(inode) != 0) found.push_back(std::string(table) + " " + local + " " + state);
    }
  }
  return found;
}

TEST(RimudListeners, NoNetworkSocketUnlessConfiguredAndThenOnlyLoopback) {
  {
    SevenNodeRimud rig("rimud-listen");
    test::LineClient client(rig.socket_path(), 5000);
    ASSERT_TRUE(client.connected()) << rig.daemon().err();
    ASSERT_TRUE(rig.daemon().stderr_shows("rimud: running (")) << rig.daemon().err();
    EXPECT_TRUE(internet_sockets_of(rig.daemon().pid()).empty())
        << "without tcp_port rimud holds an internet socket: "
        << ::testing::PrintToString(internet_sockets_of(rig.daemon().pid()));
    rig.stop_feeding();
    rig.daemon().signal(SIGTERM);
    EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
  }
  // A port free a moment ago.
  const int probe = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in any{};
  any.sin_family = AF_INET;
  any.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(probe, reinterpret_cast<const sockaddr*>(&any), sizeof any), 0);
  socklen_t length = sizeof any;
  ASSERT_EQ(::getsockname(probe, reinterpret_cast<sockaddr*>(&any), &length), 0);
  const unsigned port = ntohs(any.sin_port);
  ::close(probe);
  // The extra text lands in [socket] (the rig's configuration ends with that table).
  SevenNodeRimud rig("rimud-listen-tcp", "tcp_port = " + std::to_string(port) + "\n");
  test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  ASSERT_TRUE(rig.daemon().stderr_shows("rimud: running (")) << rig.daemon().err();
  // 127.0.0.1 and ::1 (as /proc/net spells them), listening (0A); nothing else.
  char v4[64];
  char v6[96];
  std::snprintf(v4, sizeof v4, "tcp 0100007F:%04X 0A", port);
  std::snprintf(v6, sizeof v6, "tcp6 00000000000000000000000001000000:%04X 0A", port);
  const std::vector<std::string> sockets = internet_sockets_of(rig.daemon().pid());
  EXPECT_NE(std::find(sockets.begin(), sockets.end(), v4), sockets.end()) << ::testing::PrintToString(sockets);
  for (const std::string& socket : sockets) EXPECT_TRUE(socket == v4 || socket == v6) << socket;
  rig.stop_feeding();
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
}

}  // namespace
}  // namespace rimu::robustness
