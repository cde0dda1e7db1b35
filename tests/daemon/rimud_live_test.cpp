// The live daemon, end to end: the sample log's frames written in real time, stamped with
// the host clock as the kernel would stamp them, into the FIFO of a `kind = "virtual"` source
// (this machine has neither vcan nor a serial port libserialport will open; the pipeline
// behind the source is the same). Checked: the fault is pushed to a watcher, STATS counts the
// frames, SIGHUP reopens the recorder's files (after a logrotate-style rename), SIGTERM shuts
// down cleanly with the final HEALTH in the journal, the recorded frame log replays.
#include <gtest/gtest.h>

#include <poll.h>
#include <arpa/inet.h>
#include <netinet/in.h>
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

#include <ctime>

#include "replay/virtual_source.hpp"
#include "health_shape.hpp"
#include "replay/candump/candump_reader.hpp"
#include "live_rimud_rig.hpp"
#include "rimud_process.hpp"

namespace {

using nlohmann::json;

const std::string kRimudBinary = RIMUD_BINARY;
const std::string kSampleLog = RIMUD_SAMPLE_LOG;
constexpr double kFeedSeconds = 5.0;  // the sample's fault starts at 4 s

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// How far a play_sample has got, readable while it plays.
struct Played {
  std::atomic<std::size_t> frames{0};
  std::atomic<std::int64_t> log_ns{0};  // log time of the last frame sent
  std::atomic<bool> write_failed{false};
};

// The sample's frames up to log time until_ns into the FIFO, stamped with the host clock as
// they go. send_at_ns(log time) says when, from now, a frame goes out, or nullopt to leave it
// out (an outage). Ends early once *stop is true.
void play_sample(int writer, std::int64_t until_ns,
                 const std::function<std::optional<std::int64_t>(std::int64_t)>& send_at_ns, Played& played,
                 const std::atomic<bool>* stop = nullptr) {
  rimu::replay::CandumpReader reader(kSampleLog);
  rimu::replay::CandumpRecord rec;
  std::int64_t first_ns = -1;
  const auto start = std::chrono::steady_clock::now();
  while ((stop == nullptr || !*stop) && reader.next(rec)) {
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
    played.log_ns = at_ns;
  }
}

TEST(RimudLive, SignalsRecorderSocketAndShutdown) {
  Played played;  // outlives the rig, whose destructor ends the feeder
  rimu::test::LiveRimud rig("rimud-live",
                            "[recorder]\nenabled = true\nframes_path = \"@DIR@/frames.log\"\n"
                            "journal_path = \"@DIR@/health.jsonl\"\nflush_interval_ms = 200\n");
  rimu::test::RunningProcess& daemon = rig.daemon();
  const std::string& sock = rig.socket_path();
  const std::string& cfg = rig.config_path();
  const std::string frames = rig.dir() + "/frames.log";
  const std::string journal = rig.dir() + "/health.jsonl";

  rimu::test::LineClient client(sock, 5000);
  ASSERT_TRUE(client.connected()) << daemon.err();
  EXPECT_EQ(json::parse(client.read_line(2000))["class"], "VERSION");
  client.send("?WATCH={\"enable\":true}\n");

  // The bus: frames of the sample at their own pace, stamped on the way in.
  rig.start_feeding([&](int writer, const std::atomic<bool>& stop) {
    play_sample(
        writer, static_cast<std::int64_t>(kFeedSeconds * 1e9), [](std::int64_t at_ns) { return at_ns; }, played, &stop);
  });

  // Halfway (by the log's time, however slowly the machine plays it), logrotate moves the
  // frame log away and sends SIGHUP.
  ASSERT_TRUE(rimu::test::wait_until([&] { return played.log_ns >= 2'500'000'000 || played.write_failed; },
                                     std::chrono::seconds(30)))
      << "the feed did not reach 2.5 s of the sample in 30 s\n"
      << daemon.err();
  ASSERT_EQ(std::rename(frames.c_str(), (frames + ".1").c_str()), 0);
  daemon.signal(SIGHUP);

  bool saw_fault = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!saw_fault && std::chrono::steady_clock::now() < until) {
    const std::string line = client.read_line(500);
    if (line.empty()) continue;
    const json j = json::parse(line);
    if (j["class"] != "HEALTH") continue;
    rimu::test::expect_health_shape(j, 7, "pushed live");
    saw_fault = j["sensors"][2]["state"] == "faulty";
  }
  rig.finish_feeding();
  const std::size_t fed = played.frames;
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
  EXPECT_EQ(stats["sources"][0]["frames"]["samples"].get<std::size_t>(), fed);
  EXPECT_GT(stats["recorder"]["frames"].get<std::size_t>(), 0U);
  EXPECT_GT(stats["latency"]["receipt_to_push"]["count"].get<std::size_t>(), 100U);

  // SIGHUP re-reads the configuration: a valid change only a restart applies is named, an
  // invalid one is reported with its errors, and the daemon runs on either way (what a reload
  // does apply: RimudSignals.SighupReloadsTheConfigurationWhereItCanAndSaysWhy).
  // Each rewrite waits for the verdict on the one before (rimud reads the file when it
  // handles the signal, which a loaded machine may delay).
  const std::string original = rimu::test::read_file(cfg);
  std::size_t from = daemon.err().size();
  rimu::test::write_file(cfg, original + "[daemon]\nuser = \"\"\n[imu]\nsample_rate_hz = 200\n");
  daemon.signal(SIGHUP);
  ASSERT_TRUE(
      daemon.stderr_shows("reload: " + cfg + " is valid but changes alignment.epoch_rate_hz, imu.sample_rate_hz", from))
      << daemon.err();
  from = daemon.err().size();
  rimu::test::write_file(cfg, original + "[imu]\nnode_count = 99\n");
  daemon.signal(SIGHUP);
  ASSERT_TRUE(daemon.stderr_shows("reload: " + cfg + " is not valid", from)) << daemon.err();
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
  const std::string err = daemon.err();
  EXPECT_NE(err.find("SIGHUP: recorder files reopened"), std::string::npos) << err;
  EXPECT_NE(err.find("rimud: reload: " + cfg + " unchanged"), std::string::npos) << err;
  EXPECT_NE(err.find("rimud: reload: " + cfg +
                     " is valid but changes alignment.epoch_rate_hz, imu.sample_rate_hz, which only a restart applies; "
                     "running configuration kept (nothing applied)"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("rimud: reload: " + cfg + " is not valid, running configuration kept: "), std::string::npos)
      << err;
  EXPECT_NE(err.find(cfg + ":"), std::string::npos) << "the invalid file's problems name it\n" << err;
  EXPECT_NE(err.find("SIGTERM: shutting down"), std::string::npos) << err;
  EXPECT_NE(::access(sock.c_str(), F_OK), 0) << "socket file left behind";

  // Every frame is in one of the two files: before and after the SIGHUP.
  const std::string before = rimu::test::read_file(frames + ".1");
  const std::string after = rimu::test::read_file(frames);
  EXPECT_GT(count_lines(before), 100U);
  EXPECT_GT(count_lines(after), 100U);
  EXPECT_EQ(count_lines(before) + count_lines(after), fed);

  // The journal ends with the final state; the recording replays to the same verdict.
  const std::vector<json> entries = rimu::test::parse_json_lines(rimu::test::read_file(journal));
  ASSERT_GE(entries.size(), 2U);
  for (const json& e : entries) rimu::test::expect_health_shape(e, 7, "journal");
  EXPECT_EQ(entries.back()["sensors"][2]["state"], "faulty");
  rimu::test::write_file(rig.dir() + "/all.log", before + after);
  const auto replayed =
      rimu::test::run_process({kRimudBinary, "--replay", rig.dir() + "/all.log", "--speed", "max", "--config", cfg});
  ASSERT_EQ(replayed.exit_status, 0) << replayed.err;
  const std::vector<json> timeline = rimu::test::parse_json_lines(replayed.out);
  ASSERT_FALSE(timeline.empty());
  EXPECT_EQ(timeline.back()["sensors"][2]["state"], "faulty");
}

TEST(RimudLive, HealthSocketEventsReachTheLog) {
  rimu::test::LiveRimud rig("rimud-events", "max_clients = 1\n");
  rimu::test::RunningProcess& daemon = rig.daemon();
  rimu::test::LineClient first(rig.socket_path(), 5000);
  ASSERT_TRUE(first.connected()) << daemon.err();
  EXPECT_EQ(json::parse(first.read_line(2000))["class"], "VERSION");
  rimu::test::LineClient second(rig.socket_path(), 5000);
  ASSERT_TRUE(second.connected()) << daemon.err();
  const std::string expected = "rimud: health socket: ";
  ASSERT_TRUE(daemon.stderr_shows("refused: too many clients (1 connected, max_clients 1)")) << daemon.err();
  const std::string err = daemon.err();
  const std::size_t at = err.find("refused: too many clients (1 connected, max_clients 1)");
  EXPECT_NE(err.rfind(expected, at), std::string::npos) << err;
  first.send("?HEALTH;\n");
  EXPECT_EQ(json::parse(first.read_line(2000))["class"], "HEALTH") << "the first client is still served";
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10'000), 0) << daemon.err();
}

// systemd's side of sd_notify: a datagram socket; WATCHDOG_USEC as a unit's WatchdogSec=1s.
TEST(RimudLive, KeepsTheWatchdogFedOnASilentBus) {
  const std::string notify_dir = rimu::test::make_temp_dir("rimud-watchdog-notify");
  const std::string notify_path = notify_dir + "/notify";
  const int notify = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(notify, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", notify_path.c_str());
  ASSERT_EQ(::bind(notify, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  rimu::test::LiveRimudOptions options;
  options.environment = {{"NOTIFY_SOCKET", notify_path}, {"WATCHDOG_USEC", "1000000"}};
  rimu::test::LiveRimud rig("rimud-watchdog", options);
  rimu::test::RunningProcess& daemon = rig.daemon();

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
  (void)std::system(("rm -rf '" + notify_dir + "'").c_str());
}

// A bus outage (an interface down, a harness unplugged): no frame for 3 s, then the nodes'
// frames again as real time has got to, or 300 ms later than that for the rest of the run (a
// slower path after the outage: the clock models must start again, or every epoch misses the
// nodes until the faster arrivals leave the fit window; found by system_daemon's vcan0
// down/up). The timer reports every node stale meanwhile; afterwards they must be ok.
void run_outage(std::int64_t slower_after_ns) {
  rimu::test::LiveRimud rig("rimud-outage");
  rimu::test::RunningProcess& daemon = rig.daemon();
  rimu::test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << daemon.err();
  EXPECT_EQ(json::parse(client.read_line(2000))["class"], "VERSION");
  // Log seconds [0, 3) and [6, 11], each frame sent when its log time has passed in real time.
  Played played;
  play_sample(
      rig.bus_writer(), 11'000'000'000,
      [&](std::int64_t at_ns) -> std::optional<std::int64_t> {
        if (at_ns >= 3'000'000'000 && at_ns < 6'000'000'000) return std::nullopt;
        return at_ns >= 6'000'000'000 ? at_ns + slower_after_ns : at_ns;
      },
      played);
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
    EXPECT_EQ(health["sensors"][static_cast<std::size_t>(k)]["state"], "ok")
        << "sensor " << k + 1 << ": " << health.dump();
  }
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10'000), 0) << daemon.err();
}

TEST(RimudLive, NodesAreFreshAgainAfterABusOutage) { run_outage(0); }
TEST(RimudLive, NodesAreFreshAgainAfterAnOutageThatLeavesTheirPathSlower) { run_outage(300'000'000); }

// One GET /metrics over loopback TCP: the whole reply, or "" if it did not come in 10 s.
std::string get_metrics(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string reply;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
    const std::string req = "GET /metrics HTTP/1.1\r\nHost: x\r\n\r\n";
    (void)::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    char buf[8192];
    for (;;) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 10'000) != 1) break;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      reply.append(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  return reply;
}

// The live daemon serves /metrics ([metrics] listen, port 0: the one it logs) while the
// sample plays on its bus: the node-3 fault, the source's frames and the live-only latency
// histogram are on the page, and the endpoint goes with the daemon at SIGTERM.
TEST(RimudLive, ServesMetricsWhileFramesArrive) {
  Played played;
  rimu::test::LiveRimud rig("rimud-live-metrics", "\n[metrics]\nlisten = \"127.0.0.1:0\"\n");
  rimu::test::RunningProcess& daemon = rig.daemon();
  const std::string serving = "rimud: metrics: serving http://127.0.0.1:";
  ASSERT_TRUE(daemon.stderr_shows(serving)) << daemon.err();
  const std::string err = daemon.err();
  const int port = std::stoi(err.substr(err.find(serving) + serving.size()));
  rig.start_feeding([&](int writer, const std::atomic<bool>& stop) {
    play_sample(
        writer, static_cast<std::int64_t>(kFeedSeconds * 1e9), [](std::int64_t at_ns) { return at_ns; }, played, &stop);
  });
  std::string page;
  const bool isolated = rimu::test::wait_until(
      [&] {
        page = get_metrics(port);
        return page.find("rimud_sensor_state{sensor=\"3\",node=\"0x103\",state=\"faulty\"} 1\n") != std::string::npos;
      },
      std::chrono::seconds(30));
  EXPECT_TRUE(isolated) << "node 3's bias (from 4 s) never showed on /metrics\n" << page << daemon.err();
  EXPECT_TRUE(page.starts_with("HTTP/1.1 200 OK\r\n")) << page;
  EXPECT_NE(page.find("rimud_source_up{source=\"vbus0\"} 1\n"), std::string::npos) << page;
  EXPECT_EQ(page.find("rimud_frames_total{source=\"vbus0\"} 0\n"), std::string::npos) << page;
  EXPECT_EQ(page.find("rimud_epoch_latency_seconds_count 0\n"), std::string::npos) << "no live latency\n" << page;
  rig.finish_feeding();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10'000), 0) << daemon.err();
  EXPECT_EQ(get_metrics(port), "");
}

}  // namespace
