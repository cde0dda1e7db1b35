// Black-box: the SocketCAN and serial slcan sources on this machine, which has neither a CAN
// kernel nor a UART. Both must say clearly why they are not up, keep retrying on the backoff
// schedule inside the io_context, and stop when told. (Real vcan / serial traffic is the
// QEMU system test's job.)
#include <gtest/gtest.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <vector>

#include "drivers/transport/af_can_refusal.hpp"
#include "drivers/transport/serial_slcan_source.hpp"
#include "drivers/transport/socketcan_source.hpp"

namespace rimu::drivers {
namespace {

using namespace std::chrono_literals;

constexpr int kAfCan = 29;  // AF_CAN, without <linux/can.h>

bool kernel_has_socketcan() {
  const int fd = ::socket(kAfCan, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

// Runs the io_context until `done` or, on a badly overloaded machine, 5 s have passed.
template <typename Done>
void run_until(boost::asio::io_context& io, Done done) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!done() && std::chrono::steady_clock::now() < deadline) io.run_one_for(50ms);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// What systemd's RestrictAddressFamilies= without AF_CAN installs, reduced to the one rule:
// socket(AF_CAN, ...) fails with EAFNOSUPPORT, everything else is allowed.
bool refuse_af_can_by_seccomp() {
  struct sock_filter filter[] = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(struct seccomp_data, nr)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, __NR_socket, 0, 3),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(struct seccomp_data, args[0])),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kAfCan, 0, 1),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | (EAFNOSUPPORT & SECCOMP_RET_DATA)),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
  };
  struct sock_fprog program {};
  program.len = static_cast<unsigned short>(sizeof filter / sizeof filter[0]);
  program.filter = filter;
  return ::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) == 0 && ::prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &program) == 0;
}

TEST(AfCanRefusal, EachCauseGetsItsOwnHint) {
  EXPECT_EQ(af_can_refusal_hint({false, false}), "this kernel has no SocketCAN: load the can and can_raw modules");
  const std::string filtered = af_can_refusal_hint({true, true});
  EXPECT_TRUE(contains(filtered, "seccomp filter refuses AF_CAN")) << filtered;
  EXPECT_TRUE(contains(filtered, "RestrictAddressFamilies= must list AF_CAN")) << filtered;
  EXPECT_FALSE(contains(filtered, "this kernel has no SocketCAN")) << filtered;
  const std::string either = af_can_refusal_hint({false, true});
  EXPECT_TRUE(contains(either, "RestrictAddressFamilies=")) << either;
  EXPECT_TRUE(contains(either, "load the can and can_raw modules")) << either;
}

TEST(SocketCanSource, UnderASeccompFilterRefusingAfCanTheHintNamesRestrictAddressFamilies) {
  // In a child: the filter cannot be taken off again.
  int out[2];
  ASSERT_EQ(::pipe(out), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(out[0]);
    std::string report;
    if (!refuse_af_can_by_seccomp()) {
      report = "could not install the seccomp filter";
    } else {
      boost::asio::io_context io;
      SocketCanConfig config;
      config.interface = "rimunope0";
      config.retry = RetryPolicy{5, 20};
      SocketCanSource source(io, config, 0);
      source.start();
      report = source.status().error + (probe_af_can_refusal().seccomp_filtered ? "|seccomp" : "|no seccomp");
      source.stop();
    }
    (void)!::write(out[1], report.data(), report.size());
    ::_exit(0);
  }
  ::close(out[1]);
  std::string report;
  char buffer[512];
  for (ssize_t n; (n = ::read(out[0], buffer, sizeof buffer)) > 0;) report.append(buffer, static_cast<std::size_t>(n));
  ::close(out[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << report;
  EXPECT_TRUE(contains(report, "rimunope0: socket(AF_CAN, SOCK_RAW, CAN_RAW) failed")) << report;
  EXPECT_TRUE(contains(report, "RestrictAddressFamilies= must list AF_CAN")) << report;
  EXPECT_TRUE(contains(report, "|seccomp")) << report;
}

TEST(SocketCanSource, ReportsWhyItIsNotUpAndKeepsRetrying) {
  boost::asio::io_context io;
  SocketCanConfig config;
  // On a CAN kernel (the QEMU test) the socket opens and the missing interface is the error.
  config.interface = "rimunope0";
  config.accept_ids = {0x101, 0x102};
  config.retry = RetryPolicy{5, 20};
  SocketCanSource source(io, config, 2);
  std::vector<SourceStatus> statuses;
  source.on_status([&](const std::string& name, const SourceStatus& s) {
    EXPECT_EQ(name, "rimunope0");
    statuses.push_back(s);
  });
  int frames = 0;
  source.on_frame([&](const ReceivedFrame&) { ++frames; });

  source.start();
  ASSERT_FALSE(statuses.empty());
  const SourceStatus first = statuses.front();
  EXPECT_EQ(first.state, SourceState::retrying);
  EXPECT_EQ(first.retry_in_ms, 5);
  if (kernel_has_socketcan()) {
    EXPECT_TRUE(contains(first.error, "rimunope0: no such network interface")) << first.error;
  } else {
    EXPECT_TRUE(contains(first.error, "rimunope0: socket(AF_CAN, SOCK_RAW, CAN_RAW) failed")) << first.error;
    EXPECT_TRUE(contains(first.error, "this kernel has no SocketCAN")) << first.error;
  }

  run_until(io, [&] { return source.counters().failures >= 4; });
  EXPECT_GE(source.counters().failures, 4U);
  EXPECT_EQ(source.counters().opens, 0U);
  EXPECT_EQ(frames, 0);
  ASSERT_GE(statuses.size(), 4U);
  EXPECT_EQ(statuses[1].retry_in_ms, 10);
  EXPECT_EQ(statuses[2].retry_in_ms, 20);
  EXPECT_EQ(statuses[3].retry_in_ms, 20);
  EXPECT_EQ(statuses[3].consecutive_failures, 4);
  EXPECT_EQ(source.status().state, SourceState::retrying);

  source.stop();
  EXPECT_EQ(source.status().state, SourceState::stopped);
  const auto failures = source.counters().failures;
  io.restart();
  io.run_for(60ms);
  EXPECT_EQ(source.counters().failures, failures);  // no retry after stop
}

TEST(SocketCanSource, StartsAfreshAfterStop) {
  boost::asio::io_context io;
  SocketCanSource source(io, SocketCanConfig{"rimunope2", {}, true, RetryPolicy{2, 8}, 64}, 0);
  source.start();
  run_until(io, [&] { return source.counters().failures >= 3; });
  source.stop();
  source.start();
  EXPECT_EQ(source.status().state, SourceState::retrying);
  EXPECT_EQ(source.status().consecutive_failures, 1);
  EXPECT_EQ(source.status().retry_in_ms, 2);
  const auto failures = source.counters().failures;
  io.restart();
  run_until(io, [&] { return source.counters().failures >= failures + 2; });
  EXPECT_GE(source.counters().failures, failures + 2);
  source.stop();
}

TEST(SocketCanSource, CanBeDestroyedWithARetryPending) {
  boost::asio::io_context io;
  {
    SocketCanSource source(io, SocketCanConfig{"rimunope1", {}, true, RetryPolicy{1, 1}, 64}, 0);
    source.start();
  }
  io.run_for(20ms);  // the cancelled timer's handler runs against a source that is gone
  SUCCEED();
}

TEST(SerialSlcanSource, AMissingPortIsAClearErrorAndARetry) {
  boost::asio::io_context io;
  SerialSlcanConfig config;
  config.port = "/dev/ttyRIMU_NOPE";
  config.retry = RetryPolicy{5, 10};
  SerialSlcanSource source(io, config, 1);
  std::vector<SourceStatus> statuses;
  source.on_status([&](const std::string&, const SourceStatus& s) { statuses.push_back(s); });
  source.start();
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses[0].state, SourceState::retrying);
  EXPECT_EQ(statuses[0].error, "/dev/ttyRIMU_NOPE: no such serial port (No such file or directory)");
  EXPECT_EQ(statuses[0].retry_in_ms, 5);

  run_until(io, [&] { return source.counters().failures >= 3; });
  EXPECT_GE(source.counters().failures, 3U);
  EXPECT_EQ(source.counters().opens, 0U);
  EXPECT_EQ(source.status().state, SourceState::retrying);
  EXPECT_EQ(source.status().retry_in_ms, 10);
  source.stop();
  EXPECT_EQ(source.status().state, SourceState::stopped);
}

TEST(SerialSlcanSource, APseudoTerminalIsRefusedClearly) {
  // libserialport does not drive ptys; the error must say that it is the port kind, not a
  // missing device.
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string pty = ::ptsname(master);
  boost::asio::io_context io;
  SerialSlcanSource source(io, SerialSlcanConfig{pty, 115200, SlcanBitrate::k1Mbit, RetryPolicy{5, 5}, 100}, 0);
  source.start();
  const SourceStatus status = source.status();
  source.stop();
  ::close(master);
  if (status.state == SourceState::up) {
    GTEST_FAIL() << "libserialport opened the pty " << pty << ": this test's premise is wrong";
  }
  EXPECT_EQ(status.state, SourceState::retrying);
  EXPECT_TRUE(contains(status.error, pty + ": ")) << status.error;
  EXPECT_FALSE(contains(status.error, "No such file")) << status.error;
}

TEST(SerialSlcanSource, NameIsThePortPath) {
  boost::asio::io_context io;
  SerialSlcanSource source(io, SerialSlcanConfig{"/dev/ttyUSB7", 115200, SlcanBitrate::k1Mbit, {}, 500}, 4);
  EXPECT_EQ(source.name(), "/dev/ttyUSB7");
  EXPECT_EQ(source.index(), 4);
  EXPECT_EQ(source.status().state, SourceState::stopped);
}

}  // namespace
}  // namespace rimu::drivers
