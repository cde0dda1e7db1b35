// rimuctl's side of docs/protocol.md: connect, take the VERSION greeting, send requests and
// read the objects that come back, each step with a deadline so rimuctl never hangs on a
// stuck daemon. Errors say which socket and why, in words an operator can act on.
#pragma once

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <nlohmann/json.hpp>

namespace rimu::rimuctl {

// Could not talk to rimud at all (connect, timeout, closed, garbage): exit status 2.
class ConnectionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// rimud closed the connection (at the end of a replay, or stopping): for `watch` this is
// the end of the stream, not a failure to reach rimud.
class ConnectionClosed : public ConnectionError {
 public:
  using ConnectionError::ConnectionError;
};

// rimud answered with an ERROR object: exit status 1.
class DaemonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class HealthConnection {
 public:
  HealthConnection(std::string socket_path, std::chrono::milliseconds timeout);

  const nlohmann::json& version() const { return version_; }

  void send(std::string_view request_line);  // a newline is added
  // The next object; with no timeout, waits for as long as it takes (rimuctl watch). A line
  // that is not a JSON object (`[1,2]`, `42`) is a ConnectionError: the peer is not rimud.
  nlohmann::json next_object(std::optional<std::chrono::milliseconds> timeout);
  // Sends a request and returns the reply of class `expected_class`, skipping pushed HEALTH
  // objects; an ERROR reply becomes a DaemonError.
  nlohmann::json request(std::string_view request_line, std::string_view expected_class);
  // The string at `key` of an object from the peer, `fallback` when it is absent. Any other
  // type is a ConnectionError naming the field, not nlohmann's type_error, which nothing
  // would catch: a peer's bad line must end rimuctl with a message, never an abort.
  std::string text_field(const nlohmann::json& object, const char* key, std::string fallback) const;

 private:
  std::string describe_connect_failure(const boost::system::error_code& ec) const;

  std::string path_;
  std::chrono::milliseconds timeout_;
  boost::asio::io_context io_;
  boost::asio::local::stream_protocol::socket socket_;
  std::string buffer_;
  nlohmann::json version_;
};

}  // namespace rimu::rimuctl
