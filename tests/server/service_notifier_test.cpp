// sd_notify over a real datagram socket standing in for systemd's NOTIFY_SOCKET: the
// messages a Type=notify service must send, and the watchdog's rate limit.
#include "daemon/service/service_notifier.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>

namespace rimu::daemon {
namespace {

using namespace std::chrono_literals;

class NotifySocket {
 public:
  NotifySocket() {
    path_ = std::filesystem::temp_directory_path() / ("rimud-notify-" + std::to_string(getpid()) + ".sock");
    std::filesystem::remove(path_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path_.c_str(), sizeof(a.sun_path) - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  ~NotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    close(fd_);
    std::filesystem::remove(path_);
  }
  // The next datagram, if one is waiting (sd_notify sends synchronously).
  std::optional<std::string> next() {
    char buffer[4096];
    const ssize_t n = recv(fd_, buffer, sizeof(buffer), 0);
    if (n < 0) return std::nullopt;
    return std::string(buffer, static_cast<std::size_t>(n));
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

void set_watchdog(const char* usec, pid_t pid) {
  setenv("WATCHDOG_USEC", usec, 1);
  setenv("WATCHDOG_PID", std::to_string(pid).c_str(), 1);
}

void clear_watchdog() {
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
}

TEST(ServiceNotifier, ReadyStatusAndStopping) {
  clear_watchdog();
  NotifySocket systemd;
  ServiceNotifier notifier;
  notifier.ready("1 source open, socket /run/rimud/rimud.sock");
  EXPECT_EQ(systemd.next(), "READY=1\nSTATUS=1 source open, socket /run/rimud/rimud.sock");
  notifier.status("epoch 100\nall ok");
  EXPECT_EQ(systemd.next(), "STATUS=epoch 100 all ok");  // one line, as STATUS= requires
  notifier.stopping();
  EXPECT_EQ(systemd.next(), "STOPPING=1");
  EXPECT_EQ(systemd.next(), std::nullopt);
}

TEST(ServiceNotifier, WatchdogIsRateLimitedToHalfThePeriod) {
  NotifySocket systemd;
  set_watchdog("2000000", getpid());  // WatchdogSec=2s
  ServiceNotifier notifier;
  clear_watchdog();
  ASSERT_TRUE(notifier.watchdog_enabled());
  EXPECT_EQ(notifier.watchdog_interval_us(), 1'000'000u);

  const auto t0 = ServiceNotifier::Clock::time_point{} + 100s;
  EXPECT_TRUE(notifier.watchdog(t0));
  EXPECT_EQ(systemd.next(), "WATCHDOG=1");
  // Every epoch calls it; only one keep-alive per second goes out.
  for (auto t = t0 + 10ms; t < t0 + 1s; t += 10ms) EXPECT_FALSE(notifier.watchdog(t));
  EXPECT_EQ(systemd.next(), std::nullopt);
  EXPECT_TRUE(notifier.watchdog(t0 + 1s));
  EXPECT_EQ(systemd.next(), "WATCHDOG=1");
  EXPECT_FALSE(notifier.watchdog(t0 + 1500ms));
  EXPECT_TRUE(notifier.watchdog(t0 + 2100ms));
  EXPECT_EQ(systemd.next(), "WATCHDOG=1");
  EXPECT_EQ(notifier.watchdog_pings_sent(), 3u);
}

TEST(ServiceNotifier, WatchdogForAnotherProcessIsNotOurs) {
  NotifySocket systemd;
  set_watchdog("2000000", getpid() + 1);  // e.g. inherited from a parent service
  ServiceNotifier notifier;
  clear_watchdog();
  EXPECT_FALSE(notifier.watchdog_enabled());
  EXPECT_FALSE(notifier.watchdog());
  EXPECT_EQ(systemd.next(), std::nullopt);
}

TEST(ServiceNotifier, OutsideSystemdEverythingIsANoOp) {
  clear_watchdog();
  unsetenv("NOTIFY_SOCKET");
  ServiceNotifier notifier;
  EXPECT_FALSE(notifier.watchdog_enabled());
  EXPECT_FALSE(notifier.watchdog());
  notifier.ready("x");  // must not fail or block
  notifier.status("y");
  EXPECT_EQ(notifier.watchdog_pings_sent(), 0u);
}

}  // namespace
}  // namespace rimu::daemon
