// The live daemon, end to end: the sample log's frames written in real time, stamped with
// the host clock as the kernel would stamp them, into the FIFO of a `kind = "virtual"` source
// (this machine has neither vcan nor a serial port libserialport will open; the pipeline
// behind the source is the same). Checked: the fault is pushed to a watcher, STATS counts the
// frames, SIGHUP reopens the recorder's files (after a logrotate-style rename), SIGTERM shuts
// down cleanly with the final HEALTH in the journal, the recorded frame log replays.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <thread>

#include <sys/stat.h>
#include <ctime>

#include "replay/virtual_source.hpp"
#include "health_shape.hpp"
#include "replay/candump/candump_reader.hpp"
#include "rimud_process.hpp"

namespace {

using nlohmann::json;

const std::string kRimud = RIMUD_BINARY;
const std::string kSample = RIMUD_SAMPLE_LOG;
constexpr double kFeedSeconds = 5.0;  // the sample's fault starts at 4 s

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// A scratch directory with a FIFO for a `kind = "virtual"` source, and rimud's configuration
// naming it and a health socket; `more_config` follows the [socket] table's path line.
struct FifoBus {
  explicit FifoBus(const std::string& stem)
      : dir(rimu::test::make_temp_dir(stem)), fifo(dir + "/bus.fifo"), sock(dir + "/rimud.sock"), cfg(dir + "/rimud.toml") {
    EXPECT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  }
  void write_config(const std::string& more_config = "") const {
    rimu::test::write_file(cfg, "[[source]]\nkind = \"virtual\"\npath = \"" + fifo + "\"\nname = \"vbus0\"\n" +
                                    "[socket]\npath = \"" + sock + "\"\n" + more_config);
  }
  void remove() const { (void)std::system(("rm -rf '" + dir + "'").c_str()); }

  std::string dir;
  std::string fifo;
  std::string sock;
  std::string cfg;
};

struct Played {
  std::size_t frames = 0;
  bool write_failed = false;
};

// The sample's frames up to log time until_ns into the FIFO, stamped with the host clock as
// they go. send_at_ns(log time) says when, from now, a frame goes out, or nullopt to leave it
// out (an outage).
Played play_sample(int writer, std::int64_t until_ns,
                   const std::function<std::optional<std::int64_t>(std::int64_t)>& send_at_ns) {
  Played played;
  rimu::replay::CandumpReader reader(kSample);
  rimu::replay::CandumpRecord rec;
  std::int64_t first_ns = -1;
  const auto start = std::chrono::steady_clock::now();
  while (reader.next(rec)) {
    if (first_ns < 0) first_ns = rec.time_ns;
    const std::int64_t at_ns = rec.time_ns - first_ns;
    if (at_ns > until_ns) break;
    const std::optional<std::int64_t> send_ns = send_at_ns(at_ns);
    if (!send_ns) continue;
    std::this_thread::sleep_until(start + std::chrono::nanoseconds(*send_ns));
    const rimu::replay::VirtualRecord r = rimu::replay::to_virtual_record(rec.frame, realtime_ns());
    if (::write(writer, r.data(), r.size()) != static_cast<ssize_t>(r.size())) {
      played.write_failed = true;
      break;
    }
    ++played.frames;
  }
  return played;
}

TEST(RimudLive, SignalsRecorderSocketAndShutdown) {
  const FifoBus bus("rimud-live");
  const std::string& fifo = bus.fifo;
  const std::string& sock = bus.sock;
  const std::string& cfg = bus.cfg;
  const std::string frames = bus.dir + "/frames.log";
  const std::string journal = bus.dir + "/health.jsonl";
  bus.write_config("[recorder]\nenabled = true\nframes_path = \"" + frames + "\"\njournal_path = \"" + journal +
                   "\"\nflush_interval_ms = 200\n");

  rimu::test::RunningProcess daemon({kRimud, "--config", cfg});
  rimu::test::LineClient client(sock, 5000);
  ASSERT_TRUE(client.connected()) << daemon.err();
  EXPECT_EQ(json::parse(client.read_line(2000))["class"], "VERSION");
  client.send("?WATCH={\"enable\":true}\n");

  // The bus: frames of the sample at their own pace, stamped on the way in.
  const int writer = ::open(fifo.c_str(), O_WRONLY | O_CLOEXEC);
  ASSERT_GE(writer, 0);
  std::atomic<std::size_t> fed{0};
  std::thread feeder([&] {
    fed = play_sample(writer, static_cast<std::int64_t>(kFeedSeconds * 1e9), [](std::int64_t at_ns) { return at_ns; }).frames;
  });

  // Halfway, logrotate moves the frame log away and sends SIGHUP.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ASSERT_EQ(std::rename(frames.c_str(), (frames + ".1").c_str()), 0);
  daemon.signal(SIGHUP);

  bool saw_fault = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(8);
  while (!saw_fault && std::chrono::steady_clock::now() < until) {
    const std::string line = client.read_line(500);
    if (line.empty()) continue;
    const json j = json::parse(line);
    if (j["class"] != "HEALTH") continue;
    rimu::test::expect_health_shape(j, 7, "pushed live");
    saw_fault = j["sensors"][2]["state"] == "faulty";
  }
  feeder.join();
  EXPECT_TRUE(saw_fault) << "node 3's bias (from 4 s) was not isolated live\n" << daemon.err();

  client.send("?STATS;\n");
  json stats = json::object();
  for (int i = 0; i < 200 && stats.value("class", "") != "STATS"; ++i) {
    const std::string line = client.read_line(2000);
    if (line.empty()) break;
    stats = json::parse(line);
  }
  ASSERT_EQ(stats.value("class", ""), "STATS");
  EXPECT_EQ(stats["sources"][0]["name"], "vbus0");
  EXPECT_EQ(stats["sources"][0]["state"], "up");
  EXPECT_EQ(stats["sources"][0]["frames"]["samples"].get<std::size_t>(), fed.load());
  EXPECT_GT(stats["recorder"]["frames"].get<std::size_t>(), 0U);
  EXPECT_GT(stats["latency"]["receipt_to_push"]["count"].get<std::size_t>(), 100U);

  // SIGHUP re-reads the configuration: a valid change is reported (it applies at restart),
  // an invalid one is reported with its errors, and the daemon runs on either way.
  const std::string original = rimu::test::read_file(cfg);
  rimu::test::write_file(cfg, original + "[daemon]\nuser = \"\"\n[imu]\nsample_rate_hz = 200\n");
  daemon.signal(SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  rimu::test::write_file(cfg, original + "[imu]\nnode_count = 99\n");
  daemon.signal(SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  rimu::test::write_file(cfg, original);
  client.send("?HEALTH;\n");
  bool answered = false;
  for (int i = 0; i < 200 && !answered; ++i) {
    const std::string line = client.read_line(2000);
    if (line.empty()) break;
    answered = json::parse(line)["class"] == "HEALTH";
  }
  EXPECT_TRUE(answered) << "the daemon stopped answering after the SIGHUPs";

  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(10000), 0) << daemon.err();
  ::close(writer);
  const std::string err = daemon.err();
  EXPECT_NE(err.find("SIGHUP: recorder files reopened"), std::string::npos) << err;
  EXPECT_NE(err.find("SIGHUP: " + cfg + " unchanged"), std::string::npos) << err;
  EXPECT_NE(err.find("SIGHUP: " + cfg + " has changed and is valid; restart rimud to apply it"), std::string::npos)
      << err;
  EXPECT_NE(err.find("SIGHUP: " + cfg + " is not valid; keeping the running configuration"), std::string::npos) << err;
  EXPECT_NE(err.find(cfg + ":"), std::string::npos) << "the invalid file's problems name it\n" << err;
  EXPECT_NE(err.find("SIGTERM: shutting down"), std::string::npos) << err;
  EXPECT_NE(::access(sock.c_str(), F_OK), 0) << "socket file left behind";

  // Every frame is in one of the two files: before and after the SIGHUP.
  const std::string before = rimu::test::read_file(frames + ".1");
  const std::string after = rimu::test::read_file(frames);
  EXPECT_GT(count_lines(before), 100U);
  EXPECT_GT(count_lines(after), 100U);
  EXPECT_EQ(count_lines(before) + count_lines(after), fed.load());

  // The journal ends with the final state; the recording replays to the same verdict.
  const std::vector<json> entries = rimu::test::parse_json_lines(rimu::test::read_file(journal));
  ASSERT_GE(entries.size(), 2U);
  for (const json& e : entries) rimu::test::expect_health_shape(e, 7, "journal");
  EXPECT_EQ(entries.back()["sensors"][2]["state"], "faulty");
  rimu::test::write_file(bus.dir + "/all.log", before + after);
  const auto replayed = rimu::test::run_process({kRimud, "--replay", bus.dir + "/all.log", "--speed", "max", "--config", cfg});
  ASSERT_EQ(replayed.exit_status, 0) << replayed.err;
  const std::vector<json> timeline = rimu::test::parse_json_lines(replayed.out);
  ASSERT_FALSE(timeline.empty());
  EXPECT_EQ(timeline.back()["sensors"][2]["state"], "faulty");
  bus.remove();
}

TEST(RimudLive, HealthSocketEventsReachTheLog) {
  const FifoBus bus("rimud-events");
  bus.write_config("max_clients = 1\n");
  rimu::test::RunningProcess daemon({kRimud, "--config", bus.cfg});
  rimu::test::LineClient first(bus.sock, 5000);
  ASSERT_TRUE(first.connected()) << daemon.err();
  EXPECT_EQ(json::parse(first.read_line(2000))["class"], "VERSION");
  rimu::test::LineClient second(bus.sock, 5000);
  ASSERT_TRUE(second.connected()) << daemon.err();
  const std::string expected = "rimud: health socket: ";
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (daemon.err().find("refused: 1 clients connected") == std::string::npos && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string err = daemon.err();
  const std::size_t at = err.find("refused: 1 clients connected");
  ASSERT_NE(at, std::string::npos) << err;
  EXPECT_NE(err.rfind(expected, at), std::string::npos) << err;
  first.send("?HEALTH;\n");
  EXPECT_EQ(json::parse(first.read_line(2000))["class"], "HEALTH") << "the first client is still served";
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10'000), 0) << daemon.err();
  bus.remove();
}

// systemd's side of sd_notify: a datagram socket; WATCHDOG_USEC as a unit's WatchdogSec=1s.
TEST(RimudLive, KeepsTheWatchdogFedOnASilentBus) {
  const FifoBus bus("rimud-watchdog");
  bus.write_config();
  const std::string notify_path = bus.dir + "/notify";
  const int notify = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(notify, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", notify_path.c_str());
  ASSERT_EQ(::bind(notify, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  ::setenv("NOTIFY_SOCKET", notify_path.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "1000000", 1);
  rimu::test::RunningProcess daemon({kRimud, "--config", bus.cfg});
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");

  // No frame ever comes: nodes not powered yet. Four seconds is four WatchdogSec.
  int pings = 0;
  bool ready = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  while (std::chrono::steady_clock::now() < until) {
    pollfd p{notify, POLLIN, 0};
    if (::poll(&p, 1, 100) != 1) continue;
    char message[512];
    const ssize_t n = ::recv(notify, message, sizeof message - 1, 0);
    if (n <= 0) continue;
    const std::string text(message, static_cast<std::size_t>(n));
    ready = ready || text.find("READY=1") != std::string::npos;
    if (text.find("WATCHDOG=1") != std::string::npos) ++pings;
  }
  EXPECT_TRUE(ready) << daemon.err();
  // Every half WatchdogSec (sd_watchdog_enabled(3)): about 8 in 4 s; 6 leaves room for a slow box.
  EXPECT_GE(pings, 6) << daemon.err();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10'000), 0) << daemon.err();
  ::close(notify);
  bus.remove();
}

// A bus outage (an interface down, a harness unplugged): no frame for 3 s, then the nodes'
// frames again as real time has got to, or 300 ms later than that for the rest of the run (a
// slower path after the outage: the clock models must start again, or every epoch misses the
// nodes until the faster arrivals leave the fit window; found by system_daemon's vcan0
// down/up). The timer reports every node stale meanwhile; afterwards they must be ok.
void run_outage(std::int64_t slower_after_ns) {
  const FifoBus bus("rimud-outage");
  bus.write_config();
  rimu::test::RunningProcess daemon({kRimud, "--config", bus.cfg});
  rimu::test::LineClient client(bus.sock, 5000);
  ASSERT_TRUE(client.connected()) << daemon.err();
  EXPECT_EQ(json::parse(client.read_line(2000))["class"], "VERSION");
  const int writer = ::open(bus.fifo.c_str(), O_WRONLY | O_CLOEXEC);
  ASSERT_GE(writer, 0);
  // Log seconds [0, 3) and [6, 11], each frame sent when its log time has passed in real time.
  const Played played = play_sample(writer, 11'000'000'000, [&](std::int64_t at_ns) -> std::optional<std::int64_t> {
    if (at_ns >= 3'000'000'000 && at_ns < 6'000'000'000) return std::nullopt;
    return at_ns >= 6'000'000'000 ? at_ns + slower_after_ns : at_ns;
  });
  ASSERT_FALSE(played.write_failed) << daemon.err();
  client.send("?HEALTH;\n");
  json health = json::object();
  for (int i = 0; i < 50 && health.value("class", "") != "HEALTH"; ++i) {
    const std::string line = client.read_line(2000);
    if (line.empty()) break;
    health = json::parse(line);
  }
  ASSERT_EQ(health.value("class", ""), "HEALTH") << daemon.err();
  for (int k : {0, 1, 3, 4, 5, 6}) {
    EXPECT_EQ(health["sensors"][static_cast<std::size_t>(k)]["state"], "ok") << "sensor " << k + 1 << ": " << health.dump();
  }
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10'000), 0) << daemon.err();
  ::close(writer);
  bus.remove();
}

TEST(RimudLive, NodesAreFreshAgainAfterABusOutage) { run_outage(0); }
TEST(RimudLive, NodesAreFreshAgainAfterAnOutageThatLeavesTheirPathSlower) { run_outage(300'000'000); }

}  // namespace
