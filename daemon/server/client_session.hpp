// One connected client of the health socket: reads request lines within the bounds of
// docs/protocol.md ("Limits") and writes replies and pushed objects from a bounded queue.
// The session knows framing and flow control only; what a request means is the host's job.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <boost/asio/buffer.hpp>
#include <boost/asio/generic/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>

#include "daemon/server/health_server.hpp"
#include "daemon/server/request_line_assembler.hpp"

namespace rimu::daemon {

using StreamSocket = boost::asio::generic::stream_protocol::socket;
// One serialised message (JSON + newline), shared by every watcher it is pushed to.
using SharedLine = std::shared_ptr<const std::string>;

enum class SessionEnd {
  peer_closed,
  read_error,
  write_error,
  slow_consumer,      // output queue would pass its bound
  oversized_request,  // after the ERROR was flushed (or the flush timed out)
  request_timeout,    // likewise
  idle_timeout,       // not watching and no byte for SessionLimits::idle_timeout; likewise
  server_stop,
};

// What the session asks its host to answer (with a last ERROR) before it closes.
enum class FramingFailure { oversized_request, request_timeout, idle_timeout };

class ClientSession;

class ClientSessionHost {
 public:
  virtual void handle_request_line(ClientSession& session, std::string_view line) = 0;
  virtual void handle_framing_failure(ClientSession& session, FramingFailure failure) = 0;
  virtual void session_ended(ClientSession& session, SessionEnd why) = 0;

 protected:
  ~ClientSessionHost() = default;
};

struct WatchState {
  bool enabled = false;
  std::uint32_t every_epochs = 0;  // 0 = on change only
};

struct SessionLimits {
  std::size_t max_request_bytes;
  std::size_t max_pending_bytes;
  std::chrono::milliseconds partial_request_timeout;
  // How long a closing session may take to flush its last ERROR to a client not reading.
  std::chrono::milliseconds final_flush_timeout{2000};
  // A client that is not watching and sends nothing for this long holds a slot for nothing
  // (the lockout of issue 17); 0: never.
  std::chrono::milliseconds idle_timeout{0};
};

class ClientSession : public std::enable_shared_from_this<ClientSession> {
 public:
  ClientSession(StreamSocket socket, PeerCredentials peer, std::string description, SessionLimits limits,
                ClientSessionHost& host);

  void start(SharedLine greeting);

  // Queues a message. Past the pending-bytes bound the session ends (slow_consumer) and
  // false is returned. Ignored once the session is closing.
  bool send(SharedLine line);
  // Sends `last` (exempt from the bound: it is small and the last), then ends with `why`.
  void send_and_close(SharedLine last, SessionEnd why);
  void close(SessionEnd why);
  // The host is going away: end without calling it back.
  void detach_and_close();

  const PeerCredentials& peer() const { return peer_; }
  const std::string& description() const { return description_; }
  WatchState& watch() { return watch_; }
  bool is_open() const { return state_ == State::open; }
  std::size_t pending_bytes() const { return pending_bytes_; }

 private:
  enum class State { open, closing, closed };

  void read_next();
  void on_read(const boost::system::error_code& ec, std::size_t bytes);
  void arm_timer(std::chrono::milliseconds after, FramingFailure on_expiry);
  void disarm_timer();
  void arm_idle_timer(std::chrono::steady_clock::duration after);
  void write_next();
  void on_write(const boost::system::error_code& ec, std::size_t bytes);

  StreamSocket socket_;
  boost::asio::steady_timer timer_;
  std::uint64_t timer_generation_ = 0;  // a stale expiry (re-armed since) is ignored
  bool timer_armed_ = false;
  // Its own timer: an unfinished line's deadline and the idle deadline run side by side.
  boost::asio::steady_timer idle_timer_;
  std::uint64_t idle_generation_ = 0;
  std::chrono::steady_clock::time_point last_heard_{};
  PeerCredentials peer_;
  std::string description_;
  SessionLimits limits_;
  ClientSessionHost* host_;
  State state_ = State::open;
  SessionEnd closing_reason_ = SessionEnd::peer_closed;
  WatchState watch_;

  std::array<char, 4096> read_buffer_{};
  RequestLineAssembler lines_;

  std::deque<SharedLine> queue_;
  std::size_t pending_bytes_ = 0;  // queued plus in flight
  std::vector<boost::asio::const_buffer> in_flight_;
  bool writing_ = false;
};

}  // namespace rimu::daemon
