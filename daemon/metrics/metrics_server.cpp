#include "daemon/metrics/metrics_server.hpp"

#include <array>
#include <stdexcept>
#include <utility>

#include <boost/asio/ip/address.hpp>
#include <boost/asio/write.hpp>

namespace rimu::daemon::metrics {

namespace asio = boost::asio;
using asio::ip::tcp;

class MetricsServer::Session : public std::enable_shared_from_this<MetricsServer::Session> {
 public:
  Session(MetricsServer& server, tcp::socket socket)
      : server_(server),
        alive_(server.alive_),
        socket_(std::move(socket)),
        deadline_(socket_.get_executor()),
        reader_(server.settings_.max_header_bytes) {}

  void start() {
    deadline_.expires_after(server_.settings_.connection_timeout);
    deadline_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (ec) return;
      if (!self->answered_) self->rejected();
      self->close();
    });
    read();
  }

  void respond(std::string head, std::string body) {
    answered_ = true;
    head_ = std::move(head);
    body_ = std::move(body);
    const std::array<asio::const_buffer, 2> buffers{asio::buffer(head_), asio::buffer(body_)};
    asio::async_write(socket_, buffers, [self = shared_from_this()](const boost::system::error_code&, std::size_t) {
      boost::system::error_code ignored;
      self->socket_.shutdown(tcp::socket::shutdown_send, ignored);
      self->drain();
    });
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    boost::system::error_code ignored;
    deadline_.cancel();
    socket_.close(ignored);
    if (*alive_) server_.finished(this);
  }

  RequestReader& reader() { return reader_; }

 private:
  void rejected() {
    if (*alive_) ++server_.counters_.rejected_requests;
  }

  // Closing with unread bytes queued would reset the connection and could destroy the answer
  // in flight (a refused POST's body): read and discard until the client closes, or the
  // deadline.
  void drain() {
    socket_.async_read_some(asio::buffer(buffer_),
                            [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
                              if (self->closed_) return;
                              if (ec) {
                                self->close();
                              } else {
                                self->drain();
                              }
                            });
  }

  void read() {
    socket_.async_read_some(asio::buffer(buffer_),
                            [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                              if (self->closed_) return;
                              if (ec) {
                                self->close();
                                return;
                              }
                              if (!self->reader_.feed(std::string_view(self->buffer_.data(), n))) {
                                self->read();
                                return;
                              }
                              if (*self->alive_) self->server_.answer(*self);
                            });
  }

  MetricsServer& server_;
  std::shared_ptr<bool> alive_;
  tcp::socket socket_;
  asio::steady_timer deadline_;
  RequestReader reader_;
  std::array<char, 2048> buffer_{};
  std::string head_;
  std::string body_;
  bool answered_ = false;
  bool closed_ = false;
};

MetricsServer::MetricsServer(asio::io_context& io, ServerSettings settings, Renderer renderer)
    : settings_(std::move(settings)), renderer_(std::move(renderer)), acceptor_(io), accept_retry_(io) {
  const std::string where = settings_.address + " port " + std::to_string(settings_.port);
  boost::system::error_code ec;
  const asio::ip::address address = asio::ip::make_address(settings_.address, ec);
  if (ec) throw std::runtime_error("metrics: '" + settings_.address + "' is not an IP address");
  const tcp::endpoint endpoint(address, settings_.port);
  if (acceptor_.open(endpoint.protocol(), ec) || acceptor_.set_option(tcp::acceptor::reuse_address(true), ec) ||
      acceptor_.bind(endpoint, ec) || acceptor_.listen(asio::socket_base::max_listen_connections, ec)) {
    throw std::runtime_error("metrics: cannot listen on " + where + ": " + ec.message());
  }
  port_ = acceptor_.local_endpoint().port();
}

MetricsServer::~MetricsServer() { stop(); }

void MetricsServer::start() { accept(); }

void MetricsServer::stop() {
  if (stopped_) return;
  stopped_ = true;
  *alive_ = false;
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  accept_retry_.cancel();
  const std::unordered_set<Session*> open = std::move(sessions_);
  sessions_.clear();
  for (Session* s : open) s->close();
}

void MetricsServer::accept() {
  acceptor_.async_accept([this, alive = alive_](const boost::system::error_code& ec, tcp::socket socket) {
    if (!*alive || stopped_) return;
    if (ec) {
      // Out of descriptors or a connection reset before it was accepted: try again shortly
      // rather than spin on the loop the pipeline needs.
      accept_retry_.expires_after(std::chrono::milliseconds(100));
      accept_retry_.async_wait([this, alive](const boost::system::error_code& e) {
        if (!e && *alive && !stopped_) accept();
      });
      return;
    }
    if (sessions_.size() >= settings_.max_connections) {
      ++counters_.refused_over_limit;
      boost::system::error_code ignored;
      socket.close(ignored);
    } else {
      auto session = std::make_shared<Session>(*this, std::move(socket));
      sessions_.insert(session.get());
      session->start();
    }
    accept();
  });
}

void MetricsServer::answer(Session& session) {
  const RoutedRequest& request = session.reader().result();
  if (request.route != Route::metrics) {
    ++counters_.rejected_requests;
    const std::string_view body = refusal_body(request.route);
    session.respond(response_head(request.route, "text/plain; charset=utf-8", body.size()), std::string(body));
    return;
  }
  ++counters_.scrapes;
  std::string page;
  try {
    renderer_(request.format, counters_, page);
  } catch (const std::exception&) {
    // Out of memory, most likely: this scrape fails (the connection closes unanswered and
    // Prometheus marks it down), the daemon goes on.
    ++counters_.rejected_requests;
    session.close();
    return;
  }
  std::string head = response_head(Route::metrics, content_type(request.format), page.size());
  session.respond(std::move(head), std::move(page));
}

void MetricsServer::finished(Session* session) { sessions_.erase(session); }

}  // namespace rimu::daemon::metrics
