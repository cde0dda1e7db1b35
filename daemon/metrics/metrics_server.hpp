#pragma once
// The HTTP endpoint of /metrics on the daemon's io_context (docs/daemon.md, "Metrics"). It
// shares the loop that runs the pipeline, so it never waits: reads and writes are async, a
// page is rendered at once when a request's header is in (tens of microseconds,
// docs/performance.md), and every connection is bounded in header size, in time (a
// slowloris is closed at the deadline) and in number (past the limit a connection is closed
// as soon as it is accepted). One request per connection.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_set>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include "daemon/metrics/endpoint_counters.hpp"
#include "daemon/metrics/metrics_format.hpp"
#include "daemon/metrics/metrics_request.hpp"

namespace rimu::daemon::metrics {

inline constexpr std::size_t kDefaultMaxConnections = 8;
inline constexpr std::chrono::milliseconds kDefaultConnectionTimeout{5000};

struct ServerSettings {
  std::string address = "127.0.0.1";
  std::uint16_t port = 0;  // 0: the kernel picks; port() says which
  std::size_t max_connections = kDefaultMaxConnections;
  std::chrono::milliseconds connection_timeout = kDefaultConnectionTimeout;  // request and response together
  std::size_t max_header_bytes = kDefaultMaxRequestHeaderBytes;
};

class MetricsServer {
 public:
  using Renderer = std::function<void(TextFormat, const EndpointCounters&, std::string& page)>;

  // Binds and listens; throws std::runtime_error naming the address when it cannot.
  MetricsServer(boost::asio::io_context& io, ServerSettings settings, Renderer renderer);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  void start();
  void stop();
  std::uint16_t port() const { return port_; }
  const EndpointCounters& counters() const { return counters_; }
  std::size_t open_connections() const { return sessions_.size(); }

 private:
  class Session;
  void accept();
  void answer(Session& session);
  void finished(Session* session);

  ServerSettings settings_;
  Renderer renderer_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer accept_retry_;
  std::uint16_t port_ = 0;
  bool stopped_ = false;
  EndpointCounters counters_;
  std::unordered_set<Session*> sessions_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);  // sessions outlive a stop()ped server
};

}  // namespace rimu::daemon::metrics
