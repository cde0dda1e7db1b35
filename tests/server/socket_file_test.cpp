// The socket file has its configured mode and group before any client can connect, and
// start() fails clearly on paths it must not take over.
#include <sys/inotify.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <fstream>

#include "tests/server/health_server_fixture.hpp"

namespace rimu::daemon::testing {
namespace {

using namespace std::chrono_literals;
using SocketFile = HealthServerFixture;

std::string start_error(HealthServerSettings settings, HealthProvider& provider) {
  boost::asio::io_context io;
  HealthServer server(io, std::move(settings), provider);
  try {
    server.start();
  } catch (const std::system_error& e) {
    return e.what();
  }
  return "";
}

// A group for the socket that is not the process's own: a created one as root; otherwise a
// supplementary group of this user, or at least the primary group.
gid_t other_group() {
  if (geteuid() == 0) return ensure_test_group("rimud-test-sock");
  std::vector<gid_t> groups(static_cast<std::size_t>(getgroups(0, nullptr)));
  getgroups(static_cast<int>(groups.size()), groups.data());
  for (gid_t g : groups) {
    if (g != getegid()) return g;
  }
  return getegid();
}

TEST_F(SocketFile, DefaultModeAndProcessGroup) {
  start_server();
  struct stat st {};
  ASSERT_EQ(lstat(socket_path().c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0660u);
  EXPECT_EQ(st.st_gid, getegid());
}

TEST_F(SocketFile, ConfiguredModeAndGroup) {
  const gid_t group = other_group();
  auto settings = default_settings();
  settings.unix_mode = 0640;
  settings.unix_group = group_name(group);
  start_server(settings);
  struct stat st {};
  ASSERT_EQ(lstat(socket_path().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(st.st_gid, group);
}

// The final name only ever appears by rename (IN_MOVED_TO), never by creation in place: there
// is no moment at which the path exists with the umask's mode or the wrong group.
TEST_F(SocketFile, AppearsAtomicallyByRename) {
  const int watch_fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(watch_fd, 0);
  ASSERT_GE(inotify_add_watch(watch_fd, dir_.path().c_str(), IN_CREATE | IN_MOVED_TO | IN_ATTRIB), 0);
  start_server();
  alignas(inotify_event) char buffer[8192];
  const ssize_t n = read(watch_fd, buffer, sizeof(buffer));
  close(watch_fd);
  ASSERT_GT(n, 0);
  int moved_to_final = 0;
  for (ssize_t offset = 0; offset < n;) {
    const auto* event = reinterpret_cast<const inotify_event*>(buffer + offset);
    const std::string name = event->len > 0 ? event->name : "";
    if (name == "rimud.sock") {
      EXPECT_FALSE(event->mask & IN_CREATE) << "socket file created in place";
      EXPECT_FALSE(event->mask & IN_ATTRIB) << "socket file's attributes changed after it appeared";
      if (event->mask & IN_MOVED_TO) ++moved_to_final;
    }
    offset += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
  }
  EXPECT_EQ(moved_to_final, 1);
}

// An observer polling the path while the server starts and stops repeatedly never sees it
// with another mode or group, and whenever a connect succeeds the file was already right.
TEST_F(SocketFile, NeverObservedWithOtherPermissions) {
  const gid_t group = other_group();
  auto settings = default_settings();
  settings.unix_mode = 0600;
  settings.unix_group = group_name(group);
  std::atomic<bool> done{false};
  std::atomic<int> seen{0};
  std::atomic<int> wrong{0};
  std::thread observer([&] {
    const std::string path = socket_path();
    while (!done) {
      struct stat st {};
      if (lstat(path.c_str(), &st) == 0) {
        ++seen;
        if ((st.st_mode & 07777) != 0600 || st.st_gid != group) ++wrong;
      }
    }
  });
  for (int round = 0; round < 30; ++round) {
    start_server(settings);
    io_.run([&] { server_.reset(); });
  }
  done = true;
  observer.join();
  EXPECT_GT(seen.load(), 0);
  EXPECT_EQ(wrong.load(), 0);
}

TEST_F(SocketFile, GroupPermissionsAreWhatDecidesWhoConnects) {
  if (geteuid() != 0)
    GTEST_SKIP() << "needs root to create two users and become each"
                    " (a user namespace without newuidmap maps this one uid only): run as root";
  const gid_t group = ensure_test_group("rimud-test-sock");
  const uid_t member = ensure_test_user("rimud-test-member");
  const uid_t outsider = ensure_test_user("rimud-test-peer");
  ensure_user_in_group("rimud-test-member", "rimud-test-sock");
  auto settings = default_settings();
  settings.unix_group = group_name(group);  // mode 0660 by default
  start_server(settings);
  const std::string path = socket_path();
  auto connect_errno = [&path] {
    try {
      LineClient c = LineClient::connect_unix(path);
      return c.read_line().has_value() ? 0 : 99;
    } catch (const std::system_error& e) {
      return e.code().value();
    }
  };
  pid_t as_member = 0, as_outsider = 0;
  io_.paused([&] {
    as_member = fork_as_user(member, connect_errno);
    as_outsider = fork_as_user(outsider, connect_errno);
  });
  EXPECT_EQ(wait_exit_status(as_member), 0);
  EXPECT_EQ(wait_exit_status(as_outsider), EACCES);
}

TEST_F(SocketFile, StaleSocketFromADeadServerIsReplaced) {
  {
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, socket_path().c_str(), sizeof(a.sun_path) - 1);
    ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    close(fd);  // the file stays, nobody listens: what a crash leaves
  }
  start_server();
  LineClient client = connect();
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
}

TEST_F(SocketFile, LiveServerAtThePathIsNotTakenOver) {
  start_server();
  const std::string error = start_error(default_settings(), provider_);
  EXPECT_NE(error.find(socket_path()), std::string::npos) << error;
  EXPECT_NE(error.find("another server is listening there"), std::string::npos) << error;
  LineClient client = connect();  // the first server is unharmed
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
}

TEST_F(SocketFile, StartErrorsNameThePathAndTheCause) {
  {
    std::ofstream regular(socket_path());
    regular << "not a socket";
  }
  std::string error = start_error(default_settings(), provider_);
  EXPECT_NE(error.find(socket_path() + ": exists and is not a socket"), std::string::npos) << error;

  auto missing_dir = default_settings();
  missing_dir.unix_path = dir_.file("no/such/dir/rimud.sock");
  error = start_error(missing_dir, provider_);
  EXPECT_NE(error.find(missing_dir.unix_path), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;

  auto too_long = default_settings();
  too_long.unix_path = dir_.file(std::string(120, 'x'));
  error = start_error(too_long, provider_);
  EXPECT_NE(error.find("longer than the 107 bytes"), std::string::npos) << error;

  auto bad_group = default_settings();
  bad_group.unix_path = dir_.file("b.sock");
  bad_group.unix_group = "rimud-no-such-group";
  error = start_error(bad_group, provider_);
  EXPECT_NE(error.find("group 'rimud-no-such-group' does not exist"), std::string::npos) << error;

  auto bad_admin = default_settings();
  bad_admin.unix_path = dir_.file("c.sock");
  bad_admin.admin_groups = {"rimud-no-such-admins"};
  error = start_error(bad_admin, provider_);
  EXPECT_NE(error.find("admin group: group 'rimud-no-such-admins' does not exist"), std::string::npos) << error;

  auto bad_mode = default_settings();
  bad_mode.unix_path = dir_.file("d.sock");
  bad_mode.unix_mode = 04660;
  error = start_error(bad_mode, provider_);
  EXPECT_NE(error.find("mode 04660 has bits outside 0777"), std::string::npos) << error;

  // Nothing half-made is left behind by the failures.
  for (const char* name : {"b.sock", "c.sock", "d.sock"}) {
    struct stat st {};
    EXPECT_NE(lstat(dir_.file(name).c_str(), &st), 0) << name;
  }
}

}  // namespace
}  // namespace rimu::daemon::testing
