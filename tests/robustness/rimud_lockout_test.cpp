// No local lockout (issue 17, item 3), through the real rimud and rimuctl on a real Unix
// socket: the 300 connections that never send a byte. Before, 256 were accepted and
// kept for ever and rimuctl health was refused as long as they stayed. Now one user gets
// max_clients_per_user of them, the operator's rimuctl health still answers, and the idle
// ones are closed after idle_timeout_s with an ERROR saying so.
//
// The idle client is another user: when the tests run as root, a child process that becomes
// nobody (65534) and connects over the Unix socket, as the attacker in the socket's
// group would; otherwise (no second uid to become) a child over loopback TCP, where every
// peer counts as the one user "tcp" and which the issue names too.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <stdexcept>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/daemon/live_rimud_rig.hpp"
#include "tests/daemon/rimud_process.hpp"
#include "tests/server/server_test_support.hpp"

namespace rimu::robustness {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using Client = daemon::testing::LineClient;

constexpr int kIdleConnections = 300;
constexpr int kIdleTimeout_s = 3;
constexpr uid_t kNobody = 65534;

struct Tally {
  int greeted = 0;      // VERSION: a session
  int refused = 0;      // ERROR too_many_clients, then closed
  int other = 0;        // anything else (no answer, a wrong object)
  int closed_idle = 0;  // of the greeted: ERROR idle, then closed
  std::string first_refusal;
};

std::optional<json> next_json(Client& c, std::chrono::milliseconds timeout) {
  const std::optional<std::string> line = c.read_line(timeout);
  if (!line) return std::nullopt;
  try {
    return json::parse(*line);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

// The child's whole job: open the connections, report, wait for the parent's go, then see
// each session it was given closed for idling. Results go up `report` as one JSON line each.
int idle_attacker(const std::function<std::unique_ptr<Client>()>& connect, int report, int go) {
  Tally t;
  std::vector<std::unique_ptr<Client>> kept;
  for (int i = 0; i < kIdleConnections; ++i) {
    std::unique_ptr<Client> c = connect();
    const std::optional<json> first = next_json(*c, 5s);
    if (first && first->value("class", "") == "VERSION") {
      ++t.greeted;
      kept.push_back(std::move(c));
    } else if (first && first->value("class", "") == "ERROR" && first->value("reason", "") == "too_many_clients" &&
               c->wait_closed()) {
      if (t.refused++ == 0) t.first_refusal = first->value("message", "");
    } else {
      ++t.other;
    }
  }
  const std::string opened =
      json{{"greeted", t.greeted}, {"refused", t.refused}, {"other", t.other}, {"first_refusal", t.first_refusal}}
          .dump() +
      "\n";
  if (::write(report, opened.data(), opened.size()) != static_cast<ssize_t>(opened.size())) return 3;
  char byte = 0;
  if (::read(go, &byte, 1) != 1) return 4;
  for (auto& c : kept) {
    const std::optional<json> last = next_json(*c, std::chrono::seconds(kIdleTimeout_s + 20));
    if (last && last->value("reason", "") == "idle" && c->wait_closed()) ++t.closed_idle;
  }
  const std::string closed = json{{"closed_idle", t.closed_idle}}.dump() + "\n";
  return ::write(report, closed.data(), closed.size()) == static_cast<ssize_t>(closed.size()) ? 0 : 5;
}

// A loopback port free a moment ago (rimud binds it right after; nothing else here takes ports).
std::uint16_t free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    throw std::runtime_error("cannot find a free loopback port");
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

std::string read_report_line(int fd) {
  std::string line;
  char c = 0;
  while (::read(fd, &c, 1) == 1 && c != '\n') line += c;
  return line;
}

TEST(RimudLockout, ThreeHundredIdleConnectionsDoNotLockTheOperatorOut) {
  const bool as_root = ::geteuid() == 0;
  std::string extra = "mode = 0o666\nidle_timeout_s = " + std::to_string(kIdleTimeout_s) + "\n";
  const std::uint16_t port = as_root ? 0 : free_loopback_port();
  if (!as_root) extra += "tcp_port = " + std::to_string(port) + "\n";
  // No feeder thread: fork() below must find this process single-threaded. A silent bus
  // still has HEALTH to answer with (every node stale).
  test::LiveRimud rig("rimud-lockout", extra);
  ASSERT_EQ(::chmod(rig.dir().c_str(), 0711), 0);  // nobody may reach the socket inside
  {
    test::LineClient probe(rig.socket_path(), 10'000);
    ASSERT_TRUE(probe.connected()) << rig.daemon().err();
  }

  int report[2];
  int go[2];
  ASSERT_EQ(::pipe(report), 0);
  ASSERT_EQ(::pipe(go), 0);
  const std::string path = rig.socket_path();
  std::function<std::unique_ptr<Client>()> connect = [path, port, as_root] {
    return std::make_unique<Client>(as_root ? Client::connect_unix(path) : Client::connect_tcp("127.0.0.1", port));
  };
  pid_t child = -1;
  if (as_root) {
    child = daemon::testing::fork_as_user(kNobody, [&] { return idle_attacker(connect, report[1], go[0]); });
  } else {
    child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) ::_exit(idle_attacker(connect, report[1], go[0]));
  }
  ::close(report[1]);
  ::close(go[0]);

  const json opened = json::parse(read_report_line(report[0]));
  EXPECT_EQ(opened["greeted"], 32) << opened.dump() << "\n" << rig.daemon().err();  // max_clients_per_user
  EXPECT_EQ(opened["refused"], kIdleConnections - 32) << opened.dump();
  EXPECT_EQ(opened["other"], 0) << opened.dump();
  EXPECT_EQ(opened["first_refusal"], std::string("too many clients (") +
                                         (as_root ? "uid 65534" : "the tcp user (every TCP client)") +
                                         " has 32 connections, max_clients_per_user 32)");

  // The operator, meanwhile: answered at once.
  const auto health = test::run_process({RIMUCTL_BINARY, "--socket", rig.socket_path(), "health", "--json"});
  EXPECT_EQ(health.exit_status, 0) << health.err;
  EXPECT_EQ(json::parse(health.out).value("class", ""), "HEALTH") << health.out;

  ASSERT_EQ(::write(go[1], "g", 1), 1);
  const std::string closed_line = read_report_line(report[0]);
  ASSERT_FALSE(closed_line.empty()) << "the child reported nothing after the idle timeout";
  EXPECT_EQ(json::parse(closed_line)["closed_idle"], 32) << closed_line;
  EXPECT_EQ(daemon::testing::wait_exit_status(child, 30s), 0);
  ::close(report[0]);
  ::close(go[1]);

  const auto stats = test::run_process({RIMUCTL_BINARY, "--socket", rig.socket_path(), "stats", "--json"});
  ASSERT_EQ(stats.exit_status, 0) << stats.err;
  const json server = json::parse(stats.out)["server"];
  EXPECT_EQ(server["closed_idle"], 32) << server.dump();
  EXPECT_EQ(server["refused_per_user"], kIdleConnections - 32) << server.dump();
  EXPECT_EQ(server["clients"], 1) << server.dump();  // this rimuctl
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
}

// When the answer is no, rimuctl says so in words, with rimud's reason.
TEST(RimudLockout, RimuctlSaysRimudRefusedTooManyClients) {
  test::LiveRimud rig("rimud-full", "max_clients = 2\n");
  test::LineClient first(rig.socket_path(), 10'000);
  ASSERT_TRUE(first.connected()) << rig.daemon().err();
  test::LineClient second(rig.socket_path(), 10'000);
  ASSERT_TRUE(second.connected()) << rig.daemon().err();
  ASSERT_NE(second.read_line(5000).find("VERSION"), std::string::npos);
  const auto refused = test::run_process({RIMUCTL_BINARY, "--socket", rig.socket_path(), "health"});
  EXPECT_EQ(refused.exit_status, 1) << refused.err;
  EXPECT_NE(refused.err.find("rimud refused: too many clients (2 connected, max_clients 2)"), std::string::npos)
      << refused.err;
  rig.daemon().signal(SIGTERM);
  EXPECT_EQ(rig.daemon().wait(10'000), 0) << rig.daemon().err();
}

}  // namespace
}  // namespace rimu::robustness
