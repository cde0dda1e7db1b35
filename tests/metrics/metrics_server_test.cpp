// The metrics server (daemon/metrics/metrics_server.hpp) over real loopback TCP: a scrape,
// refusals, a slowloris closed at the deadline, the connection limit. The server runs on its
// own io_context thread, as on the daemon's loop; the clients are plain blocking sockets.

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <future>
#include <chrono>
#include <string>
#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>

#include "daemon/metrics/metrics_server.hpp"

namespace rimu::daemon::metrics {
namespace {

class MetricsServerSocket : public ::testing::Test {
 protected:
  void start(ServerSettings settings) {
    server_ = std::make_unique<MetricsServer>(
        io_, settings, [this](TextFormat f, const EndpointCounters& c, std::string& page) {
          page = f == TextFormat::openmetrics ? "# EOF\n" : "scrapes " + std::to_string(c.scrapes) + "\n";
          ++renders_;
        });
    server_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  void TearDown() override {
    boost::asio::post(io_, [this] { server_->stop(); });
    work_.reset();
    if (thread_.joinable()) thread_.join();
  }
  // A counter read on the server's thread.
  template <typename F>
  auto on_loop(F f) {
    std::promise<decltype(f())> result;
    boost::asio::post(io_, [&] { result.set_value(f()); });
    return result.get_future().get();
  }

  int connect_client() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(server_->port());
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    return fd;
  }
  static void send_all(int fd, const std::string& bytes) {
    ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
  }
  // Everything until the server closes (or 10 s pass, a failure).
  static std::string read_to_close(int fd) {
    std::string out;
    std::array<char, 4096> buf{};
    for (;;) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 10'000) != 1) return out + "<timeout>";
      const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n <= 0) return out;
      out.append(buf.data(), static_cast<std::size_t>(n));
    }
  }
  std::string exchange(const std::string& request) {
    const int fd = connect_client();
    send_all(fd, request);
    std::string reply = read_to_close(fd);
    ::close(fd);
    return reply;
  }

  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_{io_.get_executor()};
  std::unique_ptr<MetricsServer> server_;
  std::thread thread_;
  std::atomic<int> renders_{0};
};

TEST_F(MetricsServerSocket, AScrapeGetsThePageAndRefusalsTheirStatus) {
  start({});
  const std::string ok = exchange("GET /metrics HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_TRUE(ok.starts_with("HTTP/1.1 200 OK\r\n")) << ok;
  EXPECT_NE(ok.find("Content-Type: text/plain; version=0.0.4; charset=utf-8\r\n"), std::string::npos);
  EXPECT_TRUE(ok.ends_with("\r\n\r\nscrapes 1\n")) << ok;
  const std::string om = exchange("GET /metrics HTTP/1.1\r\nAccept: application/openmetrics-text\r\n\r\n");
  EXPECT_NE(om.find("Content-Type: application/openmetrics-text; version=1.0.0"), std::string::npos);
  EXPECT_TRUE(om.ends_with("# EOF\n"));
  EXPECT_TRUE(exchange("GET /other HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 404 "));
  const std::string post = exchange("POST /metrics HTTP/1.1\r\nContent-Length: 5\r\n\r\nhello");
  EXPECT_TRUE(post.starts_with("HTTP/1.1 405 ")) << post;
  EXPECT_TRUE(exchange("BREW /metrics HTCPCP/1.0\r\n\r\n").starts_with("HTTP/1.1 400 "));
  EXPECT_TRUE(
      exchange("GET /metrics HTTP/1.1\r\nX: " + std::string(9000, 'a') + "\r\n\r\n").starts_with("HTTP/1.1 431 "));
  EXPECT_EQ(renders_, 2);
  EXPECT_EQ(on_loop([&] { return server_->counters().rejected_requests; }), 4U);
}

TEST_F(MetricsServerSocket, ASlowClientIsClosedAtTheDeadline) {
  ServerSettings s;
  s.connection_timeout = std::chrono::milliseconds(300);
  start(s);
  const int fd = connect_client();
  send_all(fd, "GET /metrics HTTP/1.1\r\nX-Slow: ");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(read_to_close(fd), "");  // closed without an answer
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::milliseconds(250));
  EXPECT_LT(waited, std::chrono::seconds(5));
  ::close(fd);
  EXPECT_EQ(on_loop([&] { return server_->counters().rejected_requests; }), 1U);
  EXPECT_EQ(on_loop([&] { return server_->open_connections(); }), 0U);
}

TEST_F(MetricsServerSocket, PastTheConnectionLimitAConnectionIsClosedAtOnce) {
  ServerSettings s;
  s.max_connections = 2;
  start(s);
  const int a = connect_client();
  const int b = connect_client();
  // Both accepted (the server's count says so) before the third arrives.
  while (on_loop([&] { return server_->open_connections(); }) < 2) std::this_thread::yield();
  const int c = connect_client();
  EXPECT_EQ(read_to_close(c), "");
  EXPECT_EQ(on_loop([&] { return server_->counters().refused_over_limit; }), 1U);
  // The held ones still get their answer, and a new one is served once they are done.
  send_all(a, "GET /metrics HTTP/1.1\r\n\r\n");
  EXPECT_TRUE(read_to_close(a).starts_with("HTTP/1.1 200 "));
  ::close(a);
  ::close(b);
  ::close(c);
  while (on_loop([&] { return server_->open_connections(); }) > 1) std::this_thread::yield();
  EXPECT_TRUE(exchange("GET /metrics HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 200 "));
}

TEST(MetricsServer, AnAddressInUseIsAnErrorNamingIt) {
  boost::asio::io_context io;
  MetricsServer first(io, {}, [](TextFormat, const EndpointCounters&, std::string&) {});
  ServerSettings s;
  s.port = first.port();
  try {
    MetricsServer second(io, s, [](TextFormat, const EndpointCounters&, std::string&) {});
    FAIL() << "two servers on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1 port " + std::to_string(s.port)), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rimu::daemon::metrics
