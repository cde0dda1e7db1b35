// ?RESET is for uid 0 and members of the configured admin groups (SO_PEERCRED), checked with
// a real second user: the client process runs as that user (fork + setuid) when we are root.
#include <unistd.h>

#include <thread>

#include "tests/server/health_server_fixture.hpp"

namespace rimu::daemon::testing {
namespace {

using Reset = HealthServerFixture;

// Sends one ?RESET as the current process and returns the reply.
nlohmann::json reset_reply(const std::string& path, int sensor) {
  LineClient client = LineClient::connect_unix(path);
  client.read_json();  // VERSION
  client.send("?RESET={\"sensor\":" + std::to_string(sensor) + "};\n");
  return client.read_json();
}

// Runs reset_reply as `uid` in a child process; the exit status says what it got:
// 0 = a RESET object, 1 = an ERROR with "refused" naming the uid, 2 = anything else.
int reset_as(IoThread& io, uid_t uid, const std::string& path) {
  pid_t child = 0;
  io.paused([&] {
    child = fork_as_user(uid, [&] {
      const auto reply = reset_reply(path, 3);
      if (reply.value("class", "") == "RESET" && reply.value("sensor", 0) == 3) return 0;
      const std::string message = reply.value("message", "");
      if (reply.value("class", "") == "ERROR" && message.find("?RESET refused: uid " + std::to_string(uid)) == 0 &&
          message.find("not a member of an admin group") != std::string::npos) {
        return 1;
      }
      return 2;
    });
  });
  return wait_exit_status(child);
}

const nlohmann::json kResetThree{
    {"class", "RESET"},
    {"sensor", 3},
    {"message", "sensor 3 reset: faulty -> settling (judged again at its next fresh epoch)"}};

// RootMayReset's checks for a non-root run, in a child that is root in a user namespace of its
// own, with a server of its own in there (SO_PEERCRED gives ids as the reading server's
// namespace sees them: the fixture's server, outside, would see this user). 0: all held;
// otherwise the number of the check that failed.
int root_reset_in_user_namespace(HealthServerSettings settings) {
  const std::string path = settings.unix_path;
  boost::asio::io_context io;
  ScriptedHealthProvider provider;
  HealthServer server(io, std::move(settings), provider);
  server.start();
  std::thread io_thread([&io] { io.run(); });
  nlohmann::json reply;
  try {
    reply = reset_reply(path, 3);
  } catch (...) {
  }
  io.stop();
  io_thread.join();
  if (reply != kResetThree) return 1;
  if (provider.resets.size() != 1) return 2;
  const ScriptedHealthProvider::ResetCall& call = provider.resets[0];
  if (call.sensor != 3) return 3;
  if (!call.peer.known || call.peer.uid != 0) return 4;
  if (call.peer.pid != getpid()) return 5;
  return 0;
}

TEST_F(Reset, RootMayResetAndTheProviderSeesThePeer) {
  if (geteuid() != 0) {
    auto settings = default_settings();
    settings.unix_path = dir_.file("namespace-root.sock");
    pid_t child = 0;
    io_.paused([&] { child = fork_as_namespace_root([&] { return root_reset_in_user_namespace(settings); }); });
    const int failed_check = wait_exit_status(child);
    if (failed_check == kNoUserNamespace) {
      GTEST_SKIP() << "not root, and no user namespace to be root in (unshare(CLONE_NEWUSER) refused): run as root";
    }
    EXPECT_EQ(failed_check, 0) << "1: the reply, 2: one reset, 3: its sensor, 4: peer uid 0, 5: peer pid";
    return;
  }
  start_server();
  const auto reply = reset_reply(socket_path(), 3);
  EXPECT_EQ(reply, kResetThree);
  const auto resets = io_.run([&] { return provider_.resets; });
  ASSERT_EQ(resets.size(), 1u);
  EXPECT_EQ(resets[0].sensor, 3);
  EXPECT_TRUE(resets[0].peer.known);
  EXPECT_EQ(resets[0].peer.uid, 0u);
  EXPECT_EQ(resets[0].peer.pid, getpid());
}

TEST_F(Reset, ProviderRefusalIsAnErrorNamingTheSensor) {
  auto settings = default_settings();
  settings.admin_groups = {group_name(getegid())};  // so this process is authorised, root or not
  start_server(settings);
  const auto reply = reset_reply(socket_path(), 9);
  EXPECT_EQ(reply["class"], "ERROR");
  EXPECT_EQ(reply["message"], "?RESET sensor 9: no sensor 9 (there are 7)");
}

TEST_F(Reset, OtherUserIsRefused) {
  auto settings = default_settings();
  settings.unix_mode = 0666;  // anyone may connect; only the reset is restricted
  if (geteuid() == 0) {
    ensure_test_group("rimud-test-admins");
    settings.admin_groups = {"rimud-test-admins"};
    start_server(settings);
    const uid_t peer = ensure_test_user("rimud-test-peer");
    EXPECT_EQ(reset_as(io_, peer, socket_path()), 1);
  } else {
    // Not root: this process is itself a non-root peer outside the (empty) admin set.
    start_server(settings);
    const auto reply = reset_reply(socket_path(), 3);
    EXPECT_EQ(reply["class"], "ERROR");
    EXPECT_EQ(reply["message"], "?RESET refused: uid " + std::to_string(getuid()) +
                                    " is not root and not a member of an admin group (none configured)");
  }
  EXPECT_TRUE(io_.run([&] { return provider_.resets.empty(); }));
  EXPECT_EQ(counters().resets_refused, 1u);
}

TEST_F(Reset, SupplementaryAdminGroupMemberMayReset) {
  if (geteuid() != 0)
    GTEST_SKIP() << "needs root to create a user in an admin group and become it"
                    " (a user namespace without newuidmap maps this one uid only): run as root";
  ensure_test_group("rimud-test-admins");
  const uid_t operator_uid = ensure_test_user("rimud-test-operator");
  ensure_user_in_group("rimud-test-operator", "rimud-test-admins");
  auto settings = default_settings();
  settings.unix_mode = 0666;
  settings.admin_groups = {"rimud-test-admins"};
  start_server(settings);
  EXPECT_EQ(reset_as(io_, operator_uid, socket_path()), 0);
  const auto resets = io_.run([&] { return provider_.resets; });
  ASSERT_EQ(resets.size(), 1u);
  EXPECT_EQ(resets[0].peer.uid, operator_uid);
}

TEST_F(Reset, MembershipIsReadAtRequestTime) {
  if (geteuid() != 0)
    GTEST_SKIP() << "needs root to create a user, change its groups and become it"
                    " (a user namespace without newuidmap maps this one uid only): run as root";
  ensure_test_group("rimud-test-late-admins");
  const uid_t late = ensure_test_user("rimud-test-late");
  run_as_root_ignoring_errors("gpasswd --delete rimud-test-late rimud-test-late-admins");
  auto settings = default_settings();
  settings.unix_mode = 0666;
  settings.admin_groups = {"rimud-test-late-admins"};
  start_server(settings);
  EXPECT_EQ(reset_as(io_, late, socket_path()), 1);
  ensure_user_in_group("rimud-test-late", "rimud-test-late-admins");
  EXPECT_EQ(reset_as(io_, late, socket_path()), 0);  // no restart needed
  run_as_root_ignoring_errors("gpasswd --delete rimud-test-late rimud-test-late-admins");
}

}  // namespace
}  // namespace rimu::daemon::testing
