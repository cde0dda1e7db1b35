// docs/robustness.md, "clients that connect and close 10,000 times": the health server over a
// real Unix socket, 10,000 connections opened and closed in the ways a client can close
// (before reading the greeting, with a reply unread, after reading, half-way through a
// request line). Nothing may leak (descriptors, sessions) and the server must answer after.

#include <gtest/gtest.h>

#include <dirent.h>

#include <cstddef>

#include "tests/server/health_server_fixture.hpp"

namespace rimu::daemon::testing {
namespace {

std::size_t open_descriptors() {
  std::size_t n = 0;
  if (DIR* d = ::opendir("/proc/self/fd")) {
    while (::readdir(d) != nullptr) ++n;
    ::closedir(d);
  }
  return n;
}

class ConnectClose : public HealthServerFixture {};

TEST_F(ConnectClose, TenThousandTimesLeaksNothingAndTheServerStillAnswers) {
  constexpr int kConnections = 10'000;
  start_server();
  const std::size_t descriptors_before = open_descriptors();
  for (int i = 0; i < kConnections; ++i) {
    LineClient client = LineClient::connect_unix(socket_path());
    switch (i % 4) {
      case 0: break;                                               // before the greeting
      case 1: client.send("?HEALTH;\n"); break;                    // a reply left unread
      case 2: ASSERT_TRUE(client.read_line().has_value()); break;  // read VERSION, then close
      case 3: client.send("?STA"); break;                          // half a request line
    }
  }
  EXPECT_TRUE(eventually([&] { return client_count() == 0; }, std::chrono::seconds(20)))
      << client_count() << " sessions still open";
  EXPECT_TRUE(eventually([&] { return open_descriptors() == descriptors_before; }, std::chrono::seconds(20)))
      << open_descriptors() << " descriptors open, " << descriptors_before << " before";
  const HealthServerCounters c = counters();
  EXPECT_EQ(c.accepted, static_cast<std::uint64_t>(kConnections));
  EXPECT_EQ(c.refused_full, 0U);
  LineClient last = connect();
  last.send("?HEALTH;\n");
  EXPECT_EQ(last.read_json()["class"], "HEALTH");
}

}  // namespace
}  // namespace rimu::daemon::testing
