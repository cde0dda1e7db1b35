// Socket activation as systemd does it: the listening socket is fd 3 in the service process,
// LISTEN_FDS=1 and LISTEN_PID=<its pid> in its environment. The service side runs in a forked
// child (fresh process, as systemd would exec); the test is the client.
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include "tests/server/server_test_support.hpp"

#include <gtest/gtest.h>

namespace rimu::daemon::testing {
namespace {

using namespace std::chrono_literals;
constexpr int kFirstActivationFd = 3;  // SD_LISTEN_FDS_START

int listening_unix_socket(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || listen(fd, 16) != 0) {
    throw std::system_error(errno, std::generic_category(), "activation socket " + path);
  }
  return fd;
}

// In the child: fd -> 3, the activation environment, then a HealthServer on its own loop.
// Exit codes: 10 = start() threw, 11 = started without adopting, 0 = served until killed.
[[noreturn]] void serve_as_activated_service(int fd, const std::string& unused_path, int report_pipe) {
  if (fd != kFirstActivationFd) {
    dup2(fd, kFirstActivationFd);
    close(fd);
  }
  setenv("LISTEN_FDS", "1", 1);
  setenv("LISTEN_PID", std::to_string(getpid()).c_str(), 1);
  int code = 0;
  std::string message = "started";
  try {
    boost::asio::io_context io;
    ScriptedHealthProvider provider;
    HealthServerSettings settings;
    settings.unix_path = unused_path;
    settings.release = "activated";
    HealthServer server(io, settings, provider);
    server.start();
    if (!server.adopted_activation_fds()) code = 11;
    if (getenv("LISTEN_FDS") != nullptr) message = "LISTEN_FDS still set";
    (void)!write(report_pipe, message.data(), message.size());
    close(report_pipe);
    io.run_for(20s);
  } catch (const std::exception& e) {
    message = e.what();
    (void)!write(report_pipe, message.data(), message.size());
    code = 10;
  }
  _exit(code);
}

std::string read_report(int pipe_fd) {
  std::string text;
  char buffer[512];
  ssize_t n;
  while ((n = read(pipe_fd, buffer, sizeof(buffer))) > 0) text.append(buffer, static_cast<std::size_t>(n));
  close(pipe_fd);
  return text;
}

TEST(SocketActivation, AdoptsThePassedSocketAndBindsNothing) {
  TempDir dir;
  const std::string activation_path = dir.file("activated.sock");
  const std::string unused_path = dir.file("must-not-exist.sock");
  const int listener = listening_unix_socket(activation_path);
  int report[2];
  ASSERT_EQ(pipe(report), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(report[0]);
    serve_as_activated_service(listener, unused_path, report[1]);
  }
  close(listener);
  close(report[1]);
  const std::string started = read_report(report[0]);  // the child closes it once listening
  EXPECT_EQ(started, "started");

  LineClient client = LineClient::connect_unix(activation_path);
  const auto version = client.read_json();
  EXPECT_EQ(version["class"], "VERSION");
  EXPECT_EQ(version["release"], "activated");
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
  struct stat st {};
  EXPECT_NE(lstat(unused_path.c_str(), &st), 0) << "bound its own socket despite activation";

  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status)) << "child exited early with " << WEXITSTATUS(status);
}

TEST(SocketActivation, APassedFdThatIsNotAListeningSocketIsAClearError) {
  TempDir dir;
  int not_a_socket[2];
  ASSERT_EQ(pipe(not_a_socket), 0);
  int report[2];
  ASSERT_EQ(pipe(report), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(report[0]);
    serve_as_activated_service(not_a_socket[0], dir.file("x.sock"), report[1]);
  }
  close(report[1]);
  const std::string message = read_report(report[0]);
  EXPECT_EQ(wait_exit_status(child), 10);
  EXPECT_EQ(message,
            "socket activation: fd 3 is not a listening Unix or TCP stream socket: Socket operation on non-socket");
}

TEST(SocketActivation, WithoutActivationItBindsItsOwnPath) {
  TempDir dir;
  unsetenv("LISTEN_FDS");
  unsetenv("LISTEN_PID");
  boost::asio::io_context io;
  ScriptedHealthProvider provider;
  HealthServerSettings settings;
  settings.unix_path = dir.file("own.sock");
  HealthServer server(io, settings, provider);
  server.start();
  EXPECT_FALSE(server.adopted_activation_fds());
  struct stat st {};
  EXPECT_EQ(lstat(settings.unix_path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
}

}  // namespace
}  // namespace rimu::daemon::testing
