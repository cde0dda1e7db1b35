// The real rimud, live, under two things that come from outside as signals: a file-size
// limit (systemd's LimitFSIZE=, `ulimit -f`), under which the kernel sends SIGXFSZ to a
// process that writes past it, and SIGHUP after the configuration file was edited
// (docs/robustness.md, rows "a full disk under the recorder" and "a config that changes
// under SIGHUP"); and what it listens on (issue 8, Security: no network listener unless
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
#include <cstdlib>
#include <memory>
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

// A live rimud on a FIFO bus with its socket; the bus fed at 100 Hz from a thread.
class LiveRimud {
 public:
  // file_size_limit: RLIMIT_FSIZE for rimud alone (0: none), set around the spawn only.
  LiveRimud(const std::string& stem, const std::string& extra_config, rlim_t file_size_limit = 0)
      : dir_(test::make_temp_dir(stem)) {
    fifo_ = dir_ + "/bus.fifo";
    EXPECT_EQ(::mkfifo(fifo_.c_str(), 0600), 0);
    socket_ = dir_ + "/rimud.sock";
    config_ = dir_ + "/rimud.toml";
    std::string extra = extra_config;  // "@DIR@" stands for the rig's directory
    for (std::size_t at = extra.find("@DIR@"); at != std::string::npos; at = extra.find("@DIR@")) {
      extra.replace(at, 5, dir_);
    }
    base_config_ = "[[source]]\nkind = \"virtual\"\npath = \"" + fifo_ + "\"\nname = \"vbus0\"\n[socket]\npath = \"" +
                   socket_ + "\"\n" + extra;
    test::write_file(config_, base_config_);
    rlimit saved{};
    ::getrlimit(RLIMIT_FSIZE, &saved);
    if (file_size_limit != 0) {
      const rlimit limited{file_size_limit, saved.rlim_max};
      EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
    }
    daemon_ = std::make_unique<test::RunningProcess>(std::vector<std::string>{RIMUD_BINARY, "--config", config_});
    if (file_size_limit != 0) {
      EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
    }
    writer_ = ::open(fifo_.c_str(), O_WRONLY | O_CLOEXEC);  // blocks until rimud opens it
    EXPECT_GE(writer_, 0);
    feeder_ = std::thread([this] { feed(); });
  }
  ~LiveRimud() {
    stop_feeding();
    if (writer_ >= 0) ::close(writer_);
    daemon_.reset();
    (void)std::system(("rm -rf '" + dir_ + "'").c_str());
  }
  LiveRimud(const LiveRimud&) = delete;
  LiveRimud& operator=(const LiveRimud&) = delete;

  void stop_feeding() {
    stop_ = true;
    if (feeder_.joinable()) feeder_.join();
  }
  test::RunningProcess& daemon() { return *daemon_; }
  const std::string& dir() const { return dir_; }
  const std::string& config_path() const { return config_; }
  const std::string& base_config() const { return base_config_; }
  const std::string& socket_path() const { return socket_; }
  std::size_t frames_fed() const { return fed_; }

  // One request's reply, skipping pushed objects of other classes.
  static json ask(test::LineClient& client, const std::string& request, const std::string& reply_class) {
    client.send(request + "\n");
    for (int i = 0; i < 500; ++i) {
      const std::string line = client.read_line(2000);
      if (line.empty()) break;
      json j = json::parse(line);
      if (j.value("class", "") == reply_class) return j;
    }
    return json::object();
  }

  // Waits up to 5 s for `text` in rimud's stderr, after `from` bytes of it.
  bool stderr_shows(const std::string& text, std::size_t from = 0) const {
    for (int i = 0; i < 100; ++i) {
      const std::string err = daemon_->err();
      if (err.size() > from && err.find(text, from) != std::string::npos) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

 private:
  void feed() {
    NodeTraffic traffic(7, 100.0);
    const auto start = std::chrono::steady_clock::now();
    for (std::int64_t r = 0; !stop_; ++r) {
      std::this_thread::sleep_until(start + r * 10ms);
      for (const drivers::ReceivedFrame& f : traffic.round(r)) {
        const replay::VirtualRecord rec = replay::to_virtual_record(f.frame, realtime_ns());
        if (::write(writer_, rec.data(), rec.size()) != static_cast<ssize_t>(rec.size())) return;
        ++fed_;
      }
    }
  }

  std::string dir_, fifo_, socket_, config_, base_config_;
  std::unique_ptr<test::RunningProcess> daemon_;
  int writer_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> fed_{0};
  std::thread feeder_;
};

bool alive(int pid) { return ::kill(pid, 0) == 0; }

// Before rimud ignored SIGXFSZ, the first recorder write past the limit killed it.
TEST(RimudSignals, AFileSizeLimitFailsRecorderWritesAsEfbigAndTheDaemonRunsOn) {
  constexpr std::size_t kLimitBytes = 64 * 1024;
  LiveRimud rig("rimud-fsize",
                "[recorder]\nenabled = true\nframes_path = \"@DIR@/frames.log\"\njournal_path = \"\"\n"
                "flush_interval_ms = 100\n",
                kLimitBytes);
  test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  // 700 frames/s of about 45-byte lines: the limit is reached in about 2 s.
  json stats;
  bool failing = false;
  for (int i = 0; i < 40 && !failing; ++i) {
    std::this_thread::sleep_for(250ms);
    ASSERT_TRUE(alive(rig.daemon().pid())) << "rimud died under the file-size limit\n" << rig.daemon().err();
    stats = LiveRimud::ask(client, "?STATS;", "STATS");
    ASSERT_EQ(stats.value("class", ""), "STATS") << rig.daemon().err();
    failing = stats["recorder"]["frames_file"]["write_errors"].get<std::uint64_t>() > 0;
  }
  ASSERT_TRUE(failing) << stats.dump(2);
  const json& file = stats["recorder"]["frames_file"];
  EXPECT_NE(file["error"].get<std::string>().find("File too large"), std::string::npos) << file.dump();
  EXPECT_GT(file["bytes_dropped"].get<std::uint64_t>(), 0U) << file.dump();
  EXPECT_LE(file["bytes_written"].get<std::uint64_t>(), kLimitBytes) << file.dump();
  struct stat st{};
  ASSERT_EQ(::stat((rig.dir() + "/frames.log").c_str(), &st), 0);
  EXPECT_LE(static_cast<std::size_t>(st.st_size), kLimitBytes);
  EXPECT_GT(static_cast<std::size_t>(st.st_size), kLimitBytes / 2);
  // Nothing else is lost: the pipeline goes on with every node and the socket answers.
  std::this_thread::sleep_for(300ms);
  const json health = LiveRimud::ask(client, "?HEALTH;", "HEALTH");
  ASSERT_EQ(health.value("class", ""), "HEALTH");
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

 private:
  std::string path_;
  int fd_ = -1;
  std::string received_;
};

TEST(RimudSignals, SighupRereadsTheConfigurationAndSaysWhichOfThreeItIs) {
  const std::string notify_dir = test::make_temp_dir("rimud-notify");
  NotifyListener notify(notify_dir + "/notify");
  ::setenv("NOTIFY_SOCKET", (notify_dir + "/notify").c_str(), 1);
  LiveRimud rig("rimud-sighup", "");
  ::unsetenv("NOTIFY_SOCKET");
  test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  const std::string cfg = rig.config_path();
  int last_epoch = 0;
  // After each SIGHUP the daemon serves on, with the configuration it started with.
  const auto still_serving = [&](const char* after) {
    std::this_thread::sleep_for(200ms);
    const json health = LiveRimud::ask(client, "?HEALTH;", "HEALTH");
    ASSERT_EQ(health.value("class", ""), "HEALTH") << after << "\n" << rig.daemon().err();
    EXPECT_GT(health["epoch"].get<int>(), last_epoch) << after << ": epochs stopped";
    last_epoch = health["epoch"].get<int>();
    EXPECT_EQ(health["sensors"].size(), 7U) << after;
  };
  ASSERT_TRUE(rig.stderr_shows("rimud: running (")) << rig.daemon().err();
  still_serving("start");

  // 1. Touched but not changed (a comment and white space do not change the effective one).
  std::size_t from = rig.daemon().err().size();
  test::write_file(cfg, "# edited, same settings\n" + rig.base_config() + "\n\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.stderr_shows("SIGHUP: " + cfg + " unchanged", from)) << rig.daemon().err();
  still_serving("unchanged");

  // 2. Changed and valid: reported, also as the service status; not applied until restart.
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[alignment]\nlatency_budget_us = 30000\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.stderr_shows("SIGHUP: " + cfg + " has changed and is valid; restart rimud to apply it", from))
      << rig.daemon().err();
  still_serving("changed");
  const json config = LiveRimud::ask(client, "?CONFIG;", "CONFIG");
  EXPECT_EQ(config.dump().find("30000"), std::string::npos) << "applied without a restart: " << config.dump();
  bool status_sent = false;
  for (int i = 0; i < 40 && !status_sent; ++i) {
    status_sent = notify.drain().find("STATUS=configuration changed on disk; restart to apply") != std::string::npos;
    if (!status_sent) std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(status_sent) << notify.drain();

  // 3. Not valid, in a way only the health engine used to see (the loader accepted it and a
  // restart would then have failed): refused, naming the key and its line.
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[fdi]\nflat_line_epochs = 1\n");
  const std::string line = std::to_string(std::count(rig.base_config().begin(), rig.base_config().end(), '\n') + 2);
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.stderr_shows("SIGHUP: " + cfg + " is not valid; keeping the running configuration", from))
      << rig.daemon().err();
  EXPECT_TRUE(rig.stderr_shows(cfg + ":" + line + ": fdi.flat_line_epochs:", from)) << rig.daemon().err();
  still_serving("invalid (engine)");

  // ...and a plain syntax error.
  from = rig.daemon().err().size();
  test::write_file(cfg, rig.base_config() + "[imu\n");
  rig.daemon().signal(SIGHUP);
  EXPECT_TRUE(rig.stderr_shows("SIGHUP: " + cfg + " is not valid; keeping the running configuration", from))
      << rig.daemon().err();
  still_serving("invalid (syntax)");

  rig.stop_feeding();
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
  (void)std::system(("rm -rf '" + notify_dir + "'").c_str());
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
    LiveRimud rig("rimud-listen", "");
    test::LineClient client(rig.socket_path(), 5000);
    ASSERT_TRUE(client.connected()) << rig.daemon().err();
    ASSERT_TRUE(rig.stderr_shows("rimud: running (")) << rig.daemon().err();
    EXPECT_TRUE(internet_sockets_of(rig.daemon().pid()).empty())
        << "without tcp_port rimud holds an internet socket: " << ::testing::PrintToString(internet_sockets_of(rig.daemon().pid()));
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
  LiveRimud rig("rimud-listen-tcp", "tcp_port = " + std::to_string(port) + "\n");
  test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  ASSERT_TRUE(rig.stderr_shows("rimud: running (")) << rig.daemon().err();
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
