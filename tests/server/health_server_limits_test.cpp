// The bounds of docs/protocol.md ("Limits") over real Unix sockets: request size and time,
// clients, slow consumers, and many short connections.
#include <dirent.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "tests/server/health_server_fixture.hpp"

namespace rimu::daemon::testing {
namespace {

using namespace std::chrono_literals;
using Limits = HealthServerFixture;

std::size_t open_descriptors() {
  std::size_t n = 0;
  if (DIR* d = opendir("/proc/self/fd")) {
    while (readdir(d) != nullptr) ++n;
    closedir(d);
  }
  return n;
}

TEST_F(Limits, RequestLineOfExactlyTheBoundIsAnswered) {
  start_server();
  LineClient client = connect();
  std::string line = "?HEALTH;";
  line += std::string(4096 - line.size(), ' ');
  ASSERT_EQ(line.size(), 4096u);
  client.send(line + "\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
}

TEST_F(Limits, OversizedRequestLineGetsAnErrorAndTheConnectionCloses) {
  start_server();
  LineClient client = connect();
  client.send("?HEALTH;" + std::string(4089, ' ') + "\n");  // 4097 bytes before the newline
  const auto reply = client.read_json();
  EXPECT_EQ(reply["class"], "ERROR");
  EXPECT_EQ(reply["message"], "request line longer than 4096 bytes; closing");
  EXPECT_TRUE(client.wait_closed());
  EXPECT_EQ(counters().oversized_requests, 1u);
}

TEST_F(Limits, OversizedWithoutNewlineClosesToo) {
  start_server();
  LineClient client = connect();
  client.send(std::string(3000, 'A'));
  ASSERT_TRUE(client.wait_read_by_server()) << "the server did not read the first 3000 bytes";
  client.send(std::string(3000, 'A'));  // no newline ever: the bound still applies
  const auto reply = client.read_json();
  EXPECT_EQ(reply["class"], "ERROR");
  EXPECT_NE(reply.value("message", "").find("longer than 4096 bytes"), std::string::npos);
  EXPECT_TRUE(client.wait_closed());
  EXPECT_TRUE(eventually([&] { return client_count() == 0; }));
}

TEST_F(Limits, UnfinishedRequestLineTimesOutButAnIdleClientDoesNot) {
  auto settings = default_settings();
  settings.partial_request_timeout = 200ms;
  start_server(settings);
  LineClient idle = connect();
  LineClient trickler = connect();
  trickler.send("?HEAL");
  const auto reply = trickler.read_json(5s);
  EXPECT_EQ(reply["class"], "ERROR");
  EXPECT_EQ(reply["message"], "request line not finished within 200 ms; closing");
  EXPECT_TRUE(trickler.wait_closed());
  EXPECT_EQ(counters().timed_out_requests, 1u);
  // The idle client (a watcher, say) sent nothing unfinished and is still served.
  idle.send("?HEALTH;\n");
  EXPECT_EQ(idle.read_json()["class"], "HEALTH");
}

TEST_F(Limits, CompletingTheLineInTimeCancelsTheTimeout) {
  auto settings = default_settings();
  // Long enough that a loaded machine cannot stretch the moment between the server reading
  // the first half and the test sending the second past it.
  settings.partial_request_timeout = 1s;
  start_server(settings);
  LineClient client = connect();
  client.send("?HEA");
  const auto first_half_sent = std::chrono::steady_clock::now();
  ASSERT_TRUE(client.wait_read_by_server()) << "the server did not read the first half";
  client.send("LTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
  // Past the original deadline: a timer left running would have closed the connection by
  // now (waiting longer can only make a wrong pass less likely, never a right one fail).
  std::this_thread::sleep_until(first_half_sent + settings.partial_request_timeout + 200ms);
  client.send("?VERSION;\n");
  EXPECT_EQ(client.read_json()["class"], "VERSION");
  EXPECT_EQ(counters().timed_out_requests, 0u);
}

TEST_F(Limits, TwoHundredFiftySixClientsAtOnceAndTheNextIsRefused) {
  start_server();
  std::vector<LineClient> clients;
  clients.reserve(256);
  for (int i = 0; i < 256; ++i) clients.push_back(connect());
  EXPECT_TRUE(eventually([&] { return client_count() == 256; }));
  for (auto& c : clients) c.send("?HEALTH;\n");
  for (auto& c : clients) EXPECT_EQ(c.read_json()["class"], "HEALTH");

  LineClient refused = LineClient::connect_unix(socket_path());
  const auto reply = refused.read_json();
  EXPECT_EQ(reply["class"], "ERROR");
  EXPECT_EQ(reply["message"], "too many clients (256 connected, max_clients 256)");
  EXPECT_EQ(reply["reason"], "too_many_clients");
  EXPECT_TRUE(refused.wait_closed());
  EXPECT_EQ(counters().refused_full, 1u);

  clients.pop_back();  // a slot frees, a newcomer gets it
  EXPECT_TRUE(eventually([&] { return client_count() == 255; }));
  LineClient newcomer = connect();
  newcomer.send("?HEALTH;\n");
  EXPECT_EQ(newcomer.read_json()["class"], "HEALTH");
}

// No lockout (issue 17): a client that neither watches nor asks holds a slot for nothing.
TEST_F(Limits, AnIdleClientIsClosedWithAReasonAWatcherAndATalkerAreNot) {
  auto settings = default_settings();
  settings.idle_timeout = 1s;
  start_server(settings);
  LineClient idle = connect();
  LineClient watcher = connect();
  watcher.send("?WATCH={\"enable\":true}\n");
  EXPECT_EQ(watcher.read_json()["class"], "WATCH");
  EXPECT_EQ(watcher.read_json()["class"], "HEALTH");
  // The talker asks five times a timeout, for more than a timeout: it is never idle.
  {
    LineClient talker = connect();
    const auto talking_since = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - talking_since < 1500ms) {
      talker.send("?VERSION;\n");
      EXPECT_EQ(talker.read_json()["class"], "VERSION");
      std::this_thread::sleep_for(200ms);
    }
  }  // hung up: it would be idle in its turn
  const auto closing = idle.read_json(5s);
  EXPECT_EQ(closing["class"], "ERROR");
  EXPECT_EQ(closing["reason"], "idle");
  EXPECT_EQ(closing["message"], "idle for 1 s: no request and not watching; closing");
  EXPECT_TRUE(idle.wait_closed());
  EXPECT_EQ(counters().closed_idle, 1u);
  // More than a timeout has passed since the watcher's last byte: it is still served.
  publish(nlohmann::json{{"class", "HEALTH"}, {"epoch", 7}}, true, 7);
  EXPECT_EQ(watcher.read_json()["epoch"], 7);
  // A watcher that stops watching is idle from its last byte.
  watcher.send("?WATCH={\"enable\":false}\n");
  EXPECT_EQ(watcher.read_json()["class"], "WATCH");
  EXPECT_EQ(watcher.read_json(5s)["reason"], "idle");
  EXPECT_TRUE(watcher.wait_closed());
  EXPECT_EQ(counters().closed_idle, 2u);
}

// Every TCP peer counts as the one user "tcp"; a Unix peer of the same uid is another user.
TEST_F(Limits, PerUserLimitRefusesWithAReasonOverTcpAndLeavesUnixClientsIn) {
  auto settings = default_settings();
  settings.tcp_port = 0;
  settings.max_clients_per_user = 3;
  start_server(settings);
  const std::uint16_t port = *io_.run([&] { return server_->bound_tcp_port(); });
  std::vector<LineClient> tcp;
  for (int i = 0; i < 3; ++i) {
    tcp.push_back(LineClient::connect_tcp("127.0.0.1", port));
    EXPECT_EQ(tcp.back().read_json()["class"], "VERSION") << i;
  }
  LineClient fourth = LineClient::connect_tcp("127.0.0.1", port);
  const auto refusal = fourth.read_json();
  EXPECT_EQ(refusal["class"], "ERROR");
  EXPECT_EQ(refusal["reason"], "too_many_clients");
  EXPECT_EQ(refusal["message"],
            "too many clients (the tcp user (every TCP client) has 3 connections, "
            "max_clients_per_user 3)");
  EXPECT_TRUE(fourth.wait_closed());
  LineClient unix_peer = connect();
  unix_peer.send("?HEALTH;\n");
  EXPECT_EQ(unix_peer.read_json()["class"], "HEALTH");
  EXPECT_EQ(counters().refused_per_user, 1u);
  tcp.pop_back();  // its slot is the tcp user's again
  EXPECT_TRUE(eventually([&] { return client_count() == 3; }));
  LineClient again = LineClient::connect_tcp("127.0.0.1", port);
  EXPECT_EQ(again.read_json()["class"], "VERSION");
}

// The reserve: unprivileged peers (TCP here) fill the open slots; an admin still gets in.
TEST_F(Limits, TheAdminReserveLetsAnAdminInWhenOthersFilledTheRest) {
  auto settings = default_settings();
  settings.tcp_port = 0;
  settings.max_clients = 4;
  settings.admin_reserve = 2;
  settings.admin_groups = {group_name(getegid())};  // so this process is an admin, root or not
  start_server(settings);
  const std::uint16_t port = *io_.run([&] { return server_->bound_tcp_port(); });
  std::vector<LineClient> tcp;
  for (int i = 0; i < 2; ++i) {
    tcp.push_back(LineClient::connect_tcp("127.0.0.1", port));
    EXPECT_EQ(tcp.back().read_json()["class"], "VERSION") << i;
  }
  LineClient third = LineClient::connect_tcp("127.0.0.1", port);
  const auto refusal = third.read_json();
  EXPECT_EQ(refusal["reason"], "too_many_clients");
  EXPECT_EQ(refusal["message"],
            "too many clients (2 connected; the last 2 of max_clients 4 are kept for root and the admin groups)");
  LineClient admin = connect();
  LineClient admin2 = connect();
  admin2.send("?STATS;\n");
  const auto stats = admin2.read_json();
  EXPECT_EQ(stats["server"]["admin_reserve"], 2);
  EXPECT_EQ(stats["server"]["refused_full"], 1);
  LineClient over = LineClient::connect_unix(socket_path());
  EXPECT_EQ(over.read_json()["message"], "too many clients (4 connected, max_clients 4)");
}

TEST_F(Limits, WatcherThatNeverReadsIsDroppedOthersGetEverything) {
  auto settings = default_settings();
  settings.max_pending_bytes_per_client = std::size_t{64} * 1024;
  start_server(settings);
  LineClient slow = connect();
  slow.set_receive_buffer(4096);
  slow.send("?WATCH={\"enable\":true}\n");
  LineClient fast = connect();
  fast.send("?WATCH={\"enable\":true}\n");
  EXPECT_EQ(fast.read_json()["class"], "WATCH");
  EXPECT_EQ(fast.read_json()["class"], "HEALTH");
  EXPECT_TRUE(eventually([&] { return counters().accepted == 2; }));

  constexpr std::uint64_t kEpochs = 500;
  constexpr std::uint64_t kBatch = 10;  // 25 KB in flight at most: well inside the fast client's bound
  std::atomic<std::uint64_t> received{0};
  std::atomic<bool> in_order{true};
  std::thread reader([&] {
    for (std::uint64_t expected = 1; expected <= kEpochs; ++expected) {
      const auto line = fast.read_line(10s);
      if (!line) return;
      if (nlohmann::json::parse(*line)["epoch"].get<std::uint64_t>() != expected) in_order = false;
      received = expected;
    }
  });
  // About 1.3 MB in 2.5 KB objects: far past the slow client's 64 KiB queue plus the ~200 KiB
  // the kernel buffers for a Unix stream socket.
  // The publisher waits for the fast reader so only the slow client's queue can grow.
  for (std::uint64_t epoch = 1; epoch <= kEpochs; epoch += kBatch) {
    io_.run([&] {
      for (std::uint64_t e = epoch; e < epoch + kBatch; ++e) server_->publish(health_object(e, 2000), true, e);
    });
    if (!eventually([&] { return received.load() >= epoch + kBatch - 1; }, 10s)) {
      ADD_FAILURE() << "the reading watcher stalled at epoch " << received.load() << " of " << epoch + kBatch - 1;
      break;
    }
  }
  reader.join();
  EXPECT_EQ(received.load(), kEpochs);
  EXPECT_TRUE(in_order.load());
  EXPECT_EQ(counters().dropped_slow, 1u);
  EXPECT_EQ(client_count(), 1u);
  EXPECT_TRUE(slow.wait_closed());  // what the kernel had buffered, then the end
}

TEST_F(Limits, ClientThatSendsRequestsButNeverReadsIsDropped) {
  auto settings = default_settings();
  settings.max_pending_bytes_per_client = std::size_t{64} * 1024;
  start_server(settings);
  LineClient greedy = connect();
  greedy.set_receive_buffer(4096);
  LineClient polite = connect();
  std::string burst;
  for (int i = 0; i < 200; ++i) burst += "?HEALTH;\n";
  try {
    for (int i = 0; i < 200 && counters().dropped_slow == 0; ++i) greedy.send(burst);
  } catch (const std::system_error&) {
    // EPIPE/ECONNRESET once the server has dropped it: expected.
  }
  EXPECT_TRUE(eventually([&] { return counters().dropped_slow == 1; }));
  EXPECT_TRUE(greedy.wait_closed());
  polite.send("?HEALTH;\n");
  EXPECT_EQ(polite.read_json()["class"], "HEALTH");
}

TEST_F(Limits, ConnectAndCloseManyTimesLeaksNothing) {
  start_server();
  const std::size_t descriptors_before = open_descriptors();
  for (int i = 0; i < 600; ++i) {
    LineClient client = LineClient::connect_unix(socket_path());
    switch (i % 3) {
      case 0: break;                                               // close before reading anything
      case 1: client.send("?HEALTH;\n"); break;                    // close with a reply unread
      case 2: EXPECT_TRUE(client.read_line().has_value()); break;  // read VERSION, close
    }
  }
  EXPECT_TRUE(eventually([&] { return client_count() == 0; }));
  EXPECT_TRUE(eventually([&] { return open_descriptors() == descriptors_before; }))
      << open_descriptors() << " descriptors open, " << descriptors_before << " before";
  EXPECT_EQ(counters().accepted, 600u);
  LineClient last = connect();
  last.send("?HEALTH;\n");
  EXPECT_EQ(last.read_json()["class"], "HEALTH");
}

}  // namespace
}  // namespace rimu::daemon::testing
