#include "daemon/server/client_session.hpp"

#include <algorithm>
#include <utility>

#include <boost/asio/write.hpp>

namespace rimu::daemon {
namespace {
// Gathering several queued messages into one writev keeps a busy watcher's syscalls down
// without letting one client monopolise the loop for long.
constexpr std::size_t kMaxMessagesPerWrite = 64;
}  // namespace

ClientSession::ClientSession(StreamSocket socket, PeerCredentials peer, std::string description, SessionLimits limits,
                             ClientSessionHost& host)
    : socket_(std::move(socket)),
      timer_(socket_.get_executor()),
      idle_timer_(socket_.get_executor()),
      peer_(peer),
      description_(std::move(description)),
      limits_(limits),
      host_(&host),
      lines_(limits.max_request_bytes) {}

void ClientSession::start(SharedLine greeting) {
  send(std::move(greeting));
  if (state_ != State::open) return;
  last_heard_ = std::chrono::steady_clock::now();
  if (limits_.idle_timeout.count() > 0) arm_idle_timer(limits_.idle_timeout);
  read_next();
}

// Armed once and re-armed on expiry, not at every read: the deadline counts from the client's
// last byte (last_heard_), so a busy client costs a clock read per read, no timer churn. A
// watcher is exempt (it asked to be sent things and may rightly say nothing); the timer keeps
// running so that one which stops watching and then falls silent is closed in its turn.
void ClientSession::arm_idle_timer(std::chrono::steady_clock::duration after) {
  const std::uint64_t generation = ++idle_generation_;
  idle_timer_.expires_after(after);
  idle_timer_.async_wait([self = shared_from_this(), generation](const boost::system::error_code& ec) {
    if (ec || generation != self->idle_generation_ || self->state_ != State::open) return;
    const auto silent_for = std::chrono::steady_clock::now() - self->last_heard_;
    if (self->watch_.enabled || silent_for < self->limits_.idle_timeout) {
      self->arm_idle_timer(self->watch_.enabled ? self->limits_.idle_timeout : self->limits_.idle_timeout - silent_for);
      return;
    }
    if (self->host_ != nullptr) self->host_->handle_framing_failure(*self, FramingFailure::idle_timeout);
    if (self->state_ == State::open) self->close(SessionEnd::idle_timeout);
  });
}

void ClientSession::read_next() {
  socket_.async_read_some(
      boost::asio::buffer(read_buffer_),
      [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) { self->on_read(ec, n); });
}

void ClientSession::on_read(const boost::system::error_code& ec, std::size_t bytes) {
  if (state_ != State::open) return;
  if (ec) {
    close(ec == boost::asio::error::eof ? SessionEnd::peer_closed : SessionEnd::read_error);
    return;
  }
  if (limits_.idle_timeout.count() > 0) last_heard_ = std::chrono::steady_clock::now();
  bool completed_a_line = false;
  const auto outcome = lines_.feed(std::string_view(read_buffer_.data(), bytes), [&](std::string_view line) {
    completed_a_line = true;
    if (host_ != nullptr) host_->handle_request_line(*this, line);
    return state_ == State::open;
  });
  if (state_ != State::open) return;
  if (outcome == RequestLineAssembler::Outcome::oversized) {
    if (host_ != nullptr) host_->handle_framing_failure(*this, FramingFailure::oversized_request);
    if (state_ == State::open) close(SessionEnd::oversized_request);
    return;
  }
  // The clock for an unfinished line starts at its first byte: re-arm only when a new
  // partial line began in this read.
  if (lines_.has_partial_line()) {
    if (completed_a_line || !timer_armed_) {
      arm_timer(limits_.partial_request_timeout, FramingFailure::request_timeout);
    }
  } else if (timer_armed_) {
    disarm_timer();
  }
  read_next();
}

void ClientSession::arm_timer(std::chrono::milliseconds after, FramingFailure on_expiry) {
  const std::uint64_t generation = ++timer_generation_;
  timer_armed_ = true;
  timer_.expires_after(after);
  timer_.async_wait([self = shared_from_this(), generation, on_expiry](const boost::system::error_code& ec) {
    if (ec || generation != self->timer_generation_ || self->state_ == State::closed) return;
    self->timer_armed_ = false;
    if (self->state_ == State::closing) {
      self->close(self->closing_reason_);  // the final ERROR could not be flushed in time
      return;
    }
    if (self->host_ != nullptr) self->host_->handle_framing_failure(*self, on_expiry);
    if (self->state_ == State::open) self->close(SessionEnd::request_timeout);
  });
}

void ClientSession::disarm_timer() {
  ++timer_generation_;
  timer_armed_ = false;
  timer_.cancel();
}

bool ClientSession::send(SharedLine line) {
  if (state_ != State::open) return false;
  if (pending_bytes_ + line->size() > limits_.max_pending_bytes) {
    close(SessionEnd::slow_consumer);
    return false;
  }
  pending_bytes_ += line->size();
  queue_.push_back(std::move(line));
  if (!writing_) write_next();
  return true;
}

void ClientSession::send_and_close(SharedLine last, SessionEnd why) {
  if (state_ != State::open) return;
  pending_bytes_ += last->size();
  queue_.push_back(std::move(last));
  state_ = State::closing;
  closing_reason_ = why;
  arm_timer(limits_.final_flush_timeout, FramingFailure::request_timeout);
  if (!writing_) write_next();
}

void ClientSession::write_next() {
  in_flight_.clear();
  const std::size_t n = std::min(queue_.size(), kMaxMessagesPerWrite);
  for (std::size_t i = 0; i < n; ++i) in_flight_.emplace_back(boost::asio::buffer(*queue_[i]));
  writing_ = true;
  boost::asio::async_write(socket_, in_flight_,
                           [self = shared_from_this()](const boost::system::error_code& ec, std::size_t bytes) {
                             self->on_write(ec, bytes);
                           });
}

void ClientSession::on_write(const boost::system::error_code& ec, std::size_t /*bytes*/) {
  writing_ = false;
  if (state_ == State::closed) return;
  if (ec) {
    close(SessionEnd::write_error);
    return;
  }
  for (std::size_t i = 0; i < in_flight_.size(); ++i) {
    pending_bytes_ -= queue_.front()->size();
    queue_.pop_front();
  }
  in_flight_.clear();
  if (!queue_.empty()) {
    write_next();
  } else if (state_ == State::closing) {
    close(closing_reason_);
  }
}

void ClientSession::close(SessionEnd why) {
  if (state_ == State::closed) return;
  const auto keep_alive = shared_from_this();  // the host drops its reference below
  state_ = State::closed;
  ++timer_generation_;
  timer_.cancel();
  ++idle_generation_;
  idle_timer_.cancel();
  boost::system::error_code ignored;
  socket_.shutdown(StreamSocket::shutdown_both, ignored);
  socket_.close(ignored);
  // The queue stays until the session is destroyed: an aborted write may still name it.
  ClientSessionHost* host = std::exchange(host_, nullptr);
  if (host != nullptr) host->session_ended(*this, why);
}

void ClientSession::detach_and_close() {
  host_ = nullptr;
  close(SessionEnd::server_stop);
}

}  // namespace rimu::daemon
