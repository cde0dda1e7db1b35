// The daemon's log lines off the io thread: std::cerr into a bounded queue that a thread
// writes out. A stderr nobody reads (a pipe, shrunk to one page, as journald's stream is
// when it falls behind) costs dropped lines, counted and then reported, never a wait; the
// lines that are written keep their order and are whole; the destructor writes out the rest.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/app/stderr_writer.hpp"

namespace rimu::daemon {
namespace {

TEST(StderrWriter, AStderrNobodyReadsCostsCountedLinesNeverAWait) {
  std::streambuf* const before = std::cerr.rdbuf();
  int fds[2];
  ASSERT_EQ(::pipe2(fds, O_CLOEXEC), 0);
  ASSERT_GT(::fcntl(fds[1], F_SETPIPE_SZ, 4096), 0);
  constexpr int kLines = 2000;  // ~70 KB: far more than the pipe and the 4 KiB queue
  std::uint64_t dropped = 0;
  std::uint64_t queued = 0;
  std::string received;
  std::thread reader;
  {
    StderrWriter writer(fds[1], 4096);
    for (int i = 0; i < kLines; ++i) std::cerr << "rimud: log line number " << i << std::endl;
    std::cerr << "a last line without its newline";
    dropped = writer.lines_dropped();
    queued = writer.lines_queued();
    EXPECT_GT(dropped, 0U);
    EXPECT_EQ(queued + dropped, static_cast<std::uint64_t>(kLines));
    EXPECT_EQ(writer.stats_object()["lines_dropped"], dropped);
    // The journal catches up.
    reader = std::thread([&] {
      char buf[4096];
      for (;;) {
        const ssize_t n = ::read(fds[0], buf, sizeof buf);
        if (n <= 0) return;
        received.append(buf, static_cast<std::size_t>(n));
      }
    });
  }
  ::close(fds[1]);  // the writer's thread has ended (std::cerr is its own again): EOF
  reader.join();
  ::close(fds[0]);

  EXPECT_EQ(std::cerr.rdbuf(), before) << "std::cerr not given back";

  std::istringstream in(received);
  std::string line;
  int previous = -1;
  std::uint64_t numbered = 0;
  std::uint64_t reported = 0;
  std::vector<std::string> others;
  while (std::getline(in, line)) {
    int n = 0;
    if (std::sscanf(line.c_str(), "rimud: log line number %d", &n) == 1) {
      EXPECT_GT(n, previous) << "out of order";
      previous = n;
      ++numbered;
    } else if (unsigned long long d = 0; std::sscanf(line.c_str(), "rimud: %llu log lines dropped", &d) == 1) {
      reported += d;
    } else {
      others.push_back(line);
    }
  }
  EXPECT_EQ(numbered, queued);
  EXPECT_EQ(reported, dropped) << "every dropped line reported";
  ASSERT_EQ(others.size(), 1U);
  EXPECT_EQ(others[0], "a last line without its newline");
}

}  // namespace
}  // namespace rimu::daemon
