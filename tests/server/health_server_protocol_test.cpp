// The requests and replies of docs/protocol.md over a real Unix socket.
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "tests/server/health_server_fixture.hpp"

namespace rimu::daemon::testing {
namespace {

using namespace std::chrono_literals;
using Protocol = HealthServerFixture;

TEST_F(Protocol, VersionOnConnectAndOnRequest) {
  start_server();
  LineClient client = LineClient::connect_unix(socket_path());
  const auto greeting = client.read_json();
  EXPECT_EQ(greeting,
            (nlohmann::json{{"class", "VERSION"}, {"release", "9.9.9-test"}, {"proto_major", 1}, {"proto_minor", 1}}));
  client.send("?VERSION;\n");
  EXPECT_EQ(client.read_json(), greeting);
}

TEST_F(Protocol, HealthIsTheProvidersObject) {
  start_server();
  provider_.epoch = 77;
  LineClient client = connect();
  client.send("?HEALTH;\n");
  const auto health = client.read_json();
  EXPECT_EQ(health, health_object(77));
  // The same with no ';', with CRLF and surrounding blanks.
  client.send("?HEALTH\n  ?HEALTH ;\r\n");
  EXPECT_EQ(client.read_json()["epoch"], 77);
  EXPECT_EQ(client.read_json()["epoch"], 77);
}

TEST_F(Protocol, StatsCarryTheServerCounters) {
  start_server();
  provider_.epoch = 5;
  LineClient first = connect();
  LineClient second = connect();
  second.send("?BOGUS;\n");
  EXPECT_EQ(second.read_json()["class"], "ERROR");
  first.send("?STATS;\n");
  const auto stats = first.read_json();
  EXPECT_EQ(stats["class"], "STATS");
  EXPECT_EQ(stats["epochs"], 5);
  EXPECT_EQ(stats["frames"]["sample"], 1234);
  EXPECT_EQ(stats["server"]["clients"], 2);
  EXPECT_EQ(stats["server"]["accepted"], 2);
  EXPECT_EQ(stats["server"]["malformed_requests"], 1);
  EXPECT_EQ(stats["server"]["max_clients"], 256);
}

TEST_F(Protocol, ConfigIsTheProvidersObject) {
  start_server();
  LineClient client = connect();
  client.send("?CONFIG;\n");
  EXPECT_EQ(client.read_json(), provider_.config());
}

TEST_F(Protocol, RequestsInOneWriteAreAnsweredInOrder) {
  start_server();
  LineClient client = connect();
  client.send("?CONFIG;\n?STATS;\n?HEALTH;\n?VERSION;\n");
  EXPECT_EQ(client.read_json()["class"], "CONFIG");
  EXPECT_EQ(client.read_json()["class"], "STATS");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
  EXPECT_EQ(client.read_json()["class"], "VERSION");
}

TEST_F(Protocol, RequestSplitAcrossWritesAndEmptyLines) {
  start_server();
  LineClient client = connect();
  client.send("\n\n?HEA");
  ASSERT_TRUE(client.wait_read_by_server()) << "the server did not read the partial line";
  client.send("LTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
}

TEST_F(Protocol, MalformedRequestsGetAnErrorAndTheConnectionStaysUsable) {
  start_server();
  LineClient client = connect();
  const std::vector<std::pair<std::string, std::string>> cases{
      {"HEALTH", "requests start with '?'"},
      {"?FOO;", "unknown request \"?FOO\""},
      {"?WATCH={\"enable\":", "not valid JSON"},
      {"?WATCH=[1]", "must be a JSON object"},
      {"?WATCH={\"enable\":\"yes\"}", "\"enable\" must be true or false"},
      {"?WATCH={\"every\":2}", "unknown key \"every\""},
      {"?HEALTH={}", "takes no argument"},
      {"?RESET;", "?RESET needs {\"sensor\":N}"},
      {"?RESET={\"sensor\":0}", "not a sensor number"},
      {"?HEALTH;?STATS;", "one request per line"},
      {std::string("\x01\x02\xff\xfe", 4), "not a request"},
  };
  for (const auto& [request, expected] : cases) {
    client.send(request + "\n");
    const auto reply = client.read_json();
    EXPECT_EQ(reply["class"], "ERROR") << request;
    EXPECT_NE(reply.value("message", "").find(expected), std::string::npos) << request << " -> " << reply.dump();
  }
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
  EXPECT_EQ(counters().malformed_requests, cases.size());
}

TEST_F(Protocol, ProviderFailureIsAnErrorNotACrash) {
  start_server();
  provider_.throw_on_stats = true;
  LineClient client = connect();
  client.send("?STATS;\n");
  const auto reply = client.read_json();
  EXPECT_EQ(reply["class"], "ERROR");
  EXPECT_EQ(reply["message"], "internal error answering ?STATS: counters unavailable");
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
}

TEST_F(Protocol, WatchPushesOnChangeOnly) {
  start_server();
  provider_.epoch = 10;
  LineClient watcher = connect();
  LineClient bystander = connect();
  watcher.send("?WATCH={\"enable\":true};\n");
  EXPECT_EQ(watcher.read_json(), (nlohmann::json{{"class", "WATCH"}, {"enable", true}, {"epochs", 0}}));
  EXPECT_EQ(watcher.read_json()["epoch"], 10);  // the present state, at once

  publish(health_object(11), false, 11);
  publish(health_object(12), true, 12);
  publish(health_object(13), false, 13);
  publish(health_object(14), true, 14);
  EXPECT_EQ(watcher.read_json()["epoch"], 12);
  EXPECT_EQ(watcher.read_json()["epoch"], 14);
  // Nothing else arrived: the next line is the answer to a request sent now.
  watcher.send("?VERSION;\n");
  EXPECT_EQ(watcher.read_json()["class"], "VERSION");
  // A client that did not ask to watch gets nothing pushed.
  bystander.send("?VERSION;\n");
  EXPECT_EQ(bystander.read_json()["class"], "VERSION");
}

TEST_F(Protocol, WatchEveryNthEpochAlsoPushesChangesOnce) {
  start_server();
  LineClient watcher = connect();
  watcher.send("?WATCH={\"enable\":true,\"epochs\":3}\n");
  EXPECT_EQ(watcher.read_json()["epochs"], 3);
  EXPECT_EQ(watcher.read_json()["class"], "HEALTH");
  for (std::uint64_t epoch = 1; epoch <= 10; ++epoch) {
    const bool changed = epoch == 6 || epoch == 7;  // 6 is also due: one object, not two
    publish(health_object(epoch), changed, epoch);
  }
  std::vector<std::uint64_t> received;
  received.reserve(4);
  for (int i = 0; i < 4; ++i) received.push_back(watcher.read_json()["epoch"].get<std::uint64_t>());
  EXPECT_EQ(received, (std::vector<std::uint64_t>{3, 6, 7, 9}));
  watcher.send("?VERSION;\n");
  EXPECT_EQ(watcher.read_json()["class"], "VERSION");
}

TEST_F(Protocol, WatchCanBeQueriedAndDisabled) {
  start_server();
  LineClient watcher = connect();
  watcher.send("?WATCH;\n");
  EXPECT_EQ(watcher.read_json(), (nlohmann::json{{"class", "WATCH"}, {"enable", false}, {"epochs", 0}}));
  watcher.send("?WATCH={\"epochs\":2}\n");  // cadence alone does not enable
  EXPECT_EQ(watcher.read_json(), (nlohmann::json{{"class", "WATCH"}, {"enable", false}, {"epochs", 2}}));
  watcher.send("?WATCH={\"enable\":true}\n");
  EXPECT_EQ(watcher.read_json(), (nlohmann::json{{"class", "WATCH"}, {"enable", true}, {"epochs", 2}}));
  EXPECT_EQ(watcher.read_json()["class"], "HEALTH");
  publish(health_object(2), false, 2);
  EXPECT_EQ(watcher.read_json()["epoch"], 2);
  watcher.send("?WATCH={\"enable\":false}\n");
  EXPECT_EQ(watcher.read_json(), (nlohmann::json{{"class", "WATCH"}, {"enable", false}, {"epochs", 2}}));
  publish(health_object(4), true, 4);
  watcher.send("?VERSION;\n");
  EXPECT_EQ(watcher.read_json()["class"], "VERSION");
}

TEST_F(Protocol, EveryReplyIsOneObjectOnOneLine) {
  start_server();
  LineClient client = connect();
  client.send("?HEALTH;\n?STATS;\n?CONFIG;\n?NOPE;\n");
  for (int i = 0; i < 4; ++i) {
    const auto line = client.read_line();
    ASSERT_TRUE(line.has_value());
    const auto object = nlohmann::json::parse(*line);
    EXPECT_TRUE(object.is_object());
    EXPECT_TRUE(object.contains("class")) << *line;
  }
}

// The loopback TCP listener: reachable on 127.0.0.1, bound to nothing else, and its peers
// have no credentials, so they may never reset.
// Listening sockets on `port` from /proc/net/tcp or tcp6, as hex local addresses.
std::vector<std::string> listening_addresses(const std::string& table_path, std::uint16_t port) {
  std::ifstream table(table_path);
  std::string line;
  std::getline(table, line);
  std::vector<std::string> addresses;
  while (std::getline(table, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    const auto colon = local.find(':');
    if (state == "0A" && std::stoul(local.substr(colon + 1), nullptr, 16) == port) {
      addresses.push_back(local.substr(0, colon));
    }
  }
  return addresses;
}

TEST_F(Protocol, TcpListenerIsLoopbackOnlyAndCannotReset) {
  auto settings = default_settings();
  settings.tcp_port = 0;  // an ephemeral port, so parallel tests do not collide
  start_server(settings);
  const auto port = io_.run([&] { return server_->bound_tcp_port(); });
  ASSERT_TRUE(port.has_value());
  // 127.0.0.1 and (where the host has IPv6) ::1, never a wildcard or external address.
  EXPECT_EQ(listening_addresses("/proc/net/tcp", *port), std::vector<std::string>{"0100007F"});
  const auto v6 = listening_addresses("/proc/net/tcp6", *port);
  EXPECT_LE(v6.size(), 1u);
  for (const auto& a : v6) EXPECT_EQ(a, "00000000000000000000000001000000");
  if (!v6.empty()) {
    LineClient over_v6 = LineClient::connect_tcp("::1", *port);
    EXPECT_EQ(over_v6.read_json()["class"], "VERSION");
  }

  LineClient client = LineClient::connect_tcp("127.0.0.1", *port);
  EXPECT_EQ(client.read_json()["class"], "VERSION");
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
  client.send("?RESET={\"sensor\":3}\n");
  const auto refusal = client.read_json();
  EXPECT_EQ(refusal["class"], "ERROR");
  EXPECT_NE(refusal.value("message", "").find("TCP clients may not reset"), std::string::npos);
  EXPECT_TRUE(io_.run([&] { return provider_.resets.empty(); }));
}

TEST_F(Protocol, StopRemovesTheSocketFileAndStartAgainWorks) {
  start_server();
  struct stat st {};
  ASSERT_EQ(lstat(socket_path().c_str(), &st), 0);
  LineClient client = connect();
  io_.run([&] { server_->stop(); });
  EXPECT_NE(lstat(socket_path().c_str(), &st), 0);
  EXPECT_TRUE(client.wait_closed());
  EXPECT_EQ(client_count(), 0u);
  io_.run([&] { server_->start(); });
  LineClient again = connect();
  again.send("?HEALTH;\n");
  EXPECT_EQ(again.read_json()["class"], "HEALTH");
}

}  // namespace
}  // namespace rimu::daemon::testing
