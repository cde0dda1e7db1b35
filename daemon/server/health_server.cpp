#include "daemon/server/health_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>
#include <unordered_map>
#include <utility>

#include <boost/asio/basic_socket_acceptor.hpp>
#include <boost/asio/generic/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>

#include "daemon/protocol/health_protocol.hpp"
#include "daemon/server/activation_sockets.hpp"
#include "daemon/server/client_admission.hpp"
#include "daemon/server/client_session.hpp"
#include "daemon/server/peer_authoriser.hpp"
#include "daemon/server/request_line.hpp"
#include "daemon/server/unix_socket_file.hpp"

namespace rimu::daemon {
namespace {

// Accept failing with EMFILE/ENFILE would otherwise spin: the pending connection stays ready.
constexpr std::chrono::milliseconds kAcceptRetryDelay{100};
// Descriptors rimud needs besides its clients: sources, listeners, epoll, timers, logs.
constexpr rlim_t kDescriptorsBesidesClients = 64;

SharedLine line_of(const nlohmann::json& object) {
  // replace: a provider string with invalid UTF-8 must not make a reply throw.
  return std::make_shared<const std::string>(object.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                                             '\n');
}

SharedLine error_line(const std::string& message) {
  return line_of(nlohmann::json{{protocol::kClassKey, protocol::kClassError}, {"message", message}});
}

// An ERROR that ends the connection for a reason a client should act on: "reason" is a
// fixed word a program can test (rimuctl's "rimud refused: too many clients"), the message
// the numbers.
SharedLine closing_error_line(const char* reason, const std::string& message) {
  return line_of(
      nlohmann::json{{protocol::kClassKey, protocol::kClassError}, {"reason", reason}, {"message", message}});
}

std::string duration_text(std::chrono::milliseconds t) {
  if (t.count() % 1000 == 0) return std::to_string(t.count() / 1000) + " s";
  return std::to_string(t.count()) + " ms";
}

ClientUser user_of(const PeerCredentials& peer) { return peer.known ? ClientUser{peer.uid} : ClientUser{}; }

std::string request_label(RequestKind kind) {
  std::string label(1, protocol::kRequestMark);
  label += request_word(kind);
  return label;
}

int listen_on_loopback(int family, std::uint16_t port) {
  const std::string where = (family == AF_INET ? "127.0.0.1:" : "[::1]:") + std::to_string(port);
  const int fd = socket(family, SOCK_STREAM | SOCK_CLOEXEC, IPPROTO_TCP);
  if (fd < 0)
    throw std::system_error(errno, std::generic_category(), "health TCP listener " + where + ": cannot create socket");
  auto fail = [&](const char* step) {
    const int e = errno;
    close(fd);
    throw std::system_error(e, std::generic_category(), std::string("health TCP listener ") + where + ": " + step);
  };
  const int one = 1;
  if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) fail("cannot set SO_REUSEADDR");
  int rc;
  if (family == AF_INET) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    rc = bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  } else {
    // v6-only, so the ::1 listener never also takes IPv4 traffic the 127.0.0.1 one owns.
    if (setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof(one)) != 0) fail("cannot set IPV6_V6ONLY");
    sockaddr_in6 address{};
    address.sin6_family = AF_INET6;
    address.sin6_port = htons(port);
    address.sin6_addr = in6addr_loopback;
    rc = bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  }
  if (rc != 0) fail("cannot bind");
  if (listen(fd, SOMAXCONN) != 0) fail("cannot listen");
  return fd;
}

std::uint16_t local_port(int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof(address);
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) return 0;
  if (address.ss_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in&>(address).sin_port);
  return ntohs(reinterpret_cast<const sockaddr_in6&>(address).sin6_port);
}

std::string remote_address(int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof(address);
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) return "?";
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto& a = reinterpret_cast<const sockaddr_in&>(address);
    inet_ntop(AF_INET, &a.sin_addr, text, sizeof(text));
    return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
  }
  const auto& a = reinterpret_cast<const sockaddr_in6&>(address);
  inet_ntop(AF_INET6, &a.sin6_addr, text, sizeof(text));
  return "[" + std::string(text) + "]:" + std::to_string(ntohs(a.sin6_port));
}

void raise_descriptor_limit(std::size_t max_clients) {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return;
  // Each client is one descriptor; the listeners, sources and event loop need some more.
  const rlim_t wanted = static_cast<rlim_t>(max_clients) + kDescriptorsBesidesClients;
  if (limit.rlim_cur >= wanted) return;
  limit.rlim_cur = (limit.rlim_max == RLIM_INFINITY || limit.rlim_max >= wanted) ? wanted : limit.rlim_max;
  setrlimit(RLIMIT_NOFILE, &limit);
}

}  // namespace

class HealthServer::Impl final : public ClientSessionHost {
 public:
  Impl(boost::asio::io_context& io, HealthServerSettings settings, HealthProvider& provider)
      : io_(io), settings_(std::move(settings)), provider_(provider) {}

  // Should stop() throw (it only cancels and closes), a destructor can only terminate.
  ~Impl() { stop(); }  // NOLINT(bugprone-exception-escape)

  void start();
  void stop();
  void publish(const nlohmann::json& health_object, bool changed, std::uint64_t epoch);

  std::size_t client_count() const { return client_count_.load(std::memory_order_relaxed); }
  bool wants_unchanged(std::uint64_t epoch) const;
  HealthServerCounters counters() const { return counters_; }
  std::optional<std::uint16_t> bound_tcp_port() const { return bound_tcp_port_; }
  bool adopted() const { return adopted_; }

  void handle_request_line(ClientSession& session, std::string_view line) override;
  void handle_framing_failure(ClientSession& session, FramingFailure failure) override;
  void session_ended(ClientSession& session, SessionEnd why) override;

 private:
  struct Listener {
    Listener(boost::asio::io_context& io, int family_, int fd) : acceptor(io), retry_timer(io), family(family_) {
      acceptor.assign(boost::asio::generic::stream_protocol(family, family == AF_UNIX ? 0 : IPPROTO_TCP), fd);
    }
    boost::asio::basic_socket_acceptor<boost::asio::generic::stream_protocol> acceptor;
    boost::asio::steady_timer retry_timer;
    int family;
  };

  void add_listener(int family, int fd);
  void listen_on_loopback_pair(std::uint16_t requested_port);
  void accept_next(const std::shared_ptr<Listener>& listener);
  void on_accepted(StreamSocket socket, int family);
  void answer(ClientSession& session, const Request& request);
  nlohmann::json watch_object(const WatchState& watch) const;
  nlohmann::json server_object() const;
  void event(const std::string& text) const {
    if (settings_.on_event) settings_.on_event(text);
  }

  boost::asio::io_context& io_;
  HealthServerSettings settings_;
  HealthProvider& provider_;
  std::optional<PeerAuthoriser> authoriser_;
  std::optional<ClientAdmission> admission_;
  std::vector<std::shared_ptr<Listener>> listeners_;
  std::unordered_map<ClientSession*, std::shared_ptr<ClientSession>> sessions_;
  std::atomic<std::size_t> client_count_{0};
  HealthServerCounters counters_;
  std::optional<SocketFileIdentity> own_socket_file_;
  std::optional<std::uint16_t> bound_tcp_port_;
  bool adopted_ = false;
  bool activation_taken_ = false;
  bool started_ = false;
  SharedLine version_line_;
};

void HealthServer::Impl::add_listener(int family, int fd) {
  try {
    listeners_.push_back(std::make_shared<Listener>(io_, family, fd));
  } catch (...) {
    close(fd);
    throw;
  }
}

void HealthServer::Impl::start() {
  if (started_) return;
  try {
    authoriser_.emplace(settings_.admin_groups);
    try {
      admission_.emplace(
          AdmissionLimits{settings_.max_clients, settings_.max_clients_per_user, settings_.admin_reserve});
    } catch (const std::invalid_argument& e) {
      throw std::system_error(EINVAL, std::generic_category(), std::string("health socket: ") + e.what());
    }
    const gid_t socket_group = settings_.unix_group.empty()
                                   ? getegid()
                                   : resolve_group(settings_.unix_group, "health socket " + settings_.unix_path);
    raise_descriptor_limit(settings_.max_clients);
    version_line_ = line_of({{protocol::kClassKey, protocol::kClassVersion},
                             {"release", settings_.release},
                             {"proto_major", protocol::kProtoMajor},
                             {"proto_minor", protocol::kProtoMinor}});

    bool have_unix = false;
    bool have_tcp = false;
    if (!activation_taken_) {
      activation_taken_ = true;  // LISTEN_FDS is consumed once per process
      for (const auto& s : take_activation_sockets()) {
        add_listener(s.family, s.fd);
        adopted_ = true;
        (s.family == AF_UNIX ? have_unix : have_tcp) = true;
      }
    }
    if (!have_unix) {
      const auto bound =
          listen_on_unix_path(settings_.unix_path, static_cast<mode_t>(settings_.unix_mode), socket_group);
      own_socket_file_ = bound.file;
      add_listener(AF_UNIX, bound.fd);
    }
    if (settings_.tcp_port && !have_tcp) listen_on_loopback_pair(*settings_.tcp_port);
  } catch (...) {
    stop();
    throw;
  }
  started_ = true;
  for (const auto& listener : listeners_) accept_next(listener);
}

// 127.0.0.1 and ::1 on one port. With port 0 the kernel picks the IPv4 port, which may be
// taken on IPv6: then both are given up and another port is tried.
void HealthServer::Impl::listen_on_loopback_pair(std::uint16_t requested_port) {
  constexpr int kAttemptsForAnyPort = 8;
  for (int attempt = 1;; ++attempt) {
    const int v4 = listen_on_loopback(AF_INET, requested_port);
    const std::uint16_t port = local_port(v4);
    int v6 = -1;
    try {
      v6 = listen_on_loopback(AF_INET6, port);
    } catch (const std::system_error& e) {
      const int error = e.code().value();
      if (error == EADDRINUSE && requested_port == 0 && attempt < kAttemptsForAnyPort) {
        close(v4);
        continue;
      }
      if (error != EADDRNOTAVAIL && error != EAFNOSUPPORT) {
        close(v4);
        throw;
      }
      // A host without IPv6 still gets the IPv4 loopback listener.
      event(std::string("no IPv6 loopback listener: ") + e.what());
    }
    add_listener(AF_INET, v4);
    if (v6 >= 0) add_listener(AF_INET6, v6);
    bound_tcp_port_ = port;
    return;
  }
}

void HealthServer::Impl::stop() {
  for (auto& listener : listeners_) {
    boost::system::error_code ignored;
    listener->retry_timer.cancel();
    listener->acceptor.close(ignored);
  }
  listeners_.clear();
  auto sessions = std::move(sessions_);
  sessions_.clear();
  client_count_.store(0, std::memory_order_relaxed);
  for (auto& [raw, session] : sessions) session->detach_and_close();
  if (own_socket_file_) {
    remove_socket_file_if_ours(settings_.unix_path, *own_socket_file_);
    own_socket_file_.reset();
  }
  bound_tcp_port_.reset();
  admission_.reset();  // the sessions went without session_ended: start() counts afresh
  started_ = false;
}

void HealthServer::Impl::accept_next(const std::shared_ptr<Listener>& listener) {
  // Handlers hold the listener weakly: after stop() a completion already queued (even a
  // successful one) finds it gone and does nothing.
  listener->acceptor.async_accept(
      [this, weak = std::weak_ptr<Listener>(listener)](const boost::system::error_code& ec, StreamSocket socket) {
        const auto l = weak.lock();
        if (!l || ec == boost::asio::error::operation_aborted || !l->acceptor.is_open()) return;
        if (!ec) {
          on_accepted(std::move(socket), l->family);
          accept_next(l);
          return;
        }
        if (ec.value() == EMFILE || ec.value() == ENFILE || ec.value() == ENOBUFS || ec.value() == ENOMEM) {
          event("accept on health socket failed (" + ec.message() + "); retrying shortly");
          l->retry_timer.expires_after(kAcceptRetryDelay);
          l->retry_timer.async_wait([this, weak](const boost::system::error_code& wait_ec) {
            const auto again = weak.lock();
            if (!wait_ec && again && again->acceptor.is_open()) accept_next(again);
          });
          return;
        }
        accept_next(l);  // ECONNABORTED and the like concern one connection only
      });
}

void HealthServer::Impl::on_accepted(StreamSocket socket, int family) {
  PeerCredentials peer{0, 0, 0, false};
  std::string description;
  if (family == AF_UNIX) {
    ucred credentials{};
    socklen_t length = sizeof(credentials);
    if (getsockopt(socket.native_handle(), SOL_SOCKET, SO_PEERCRED, &credentials, &length) == 0) {
      peer = PeerCredentials{credentials.pid, credentials.uid, credentials.gid, true};
      description = "client pid " + std::to_string(credentials.pid) + " uid " + std::to_string(credentials.uid);
    } else {
      description = "client (no credentials)";
    }
  } else {
    description = "TCP client " + remote_address(socket.native_handle());
  }

  const ClientUser user = user_of(peer);
  const AdmissionDecision decision = admission_->admit(user, [&] { return authoriser_->authorise(peer).allowed; });
  if (!decision.admitted()) {
    ++(decision.refusal == AdmissionRefusal::per_user_limit ? counters_.refused_per_user : counters_.refused_full);
    // Best effort and non-blocking: the refused client gets a reason if it is listening.
    const auto refusal = closing_error_line(protocol::kReasonTooManyClients, decision.message);
    boost::system::error_code ignored;
    socket.non_blocking(true, ignored);
    socket.write_some(boost::asio::buffer(*refusal), ignored);
    socket.close(ignored);
    event(description + " refused: " + decision.message);
    return;
  }
  auto session = std::make_shared<ClientSession>(
      std::move(socket), peer, std::move(description),
      SessionLimits{settings_.max_request_bytes, settings_.max_pending_bytes_per_client,
                    settings_.partial_request_timeout, SessionLimits{}.final_flush_timeout, settings_.idle_timeout},
      *this);
  sessions_.emplace(session.get(), session);
  client_count_.store(sessions_.size(), std::memory_order_relaxed);
  ++counters_.accepted;
  session->start(version_line_);
}

void HealthServer::Impl::session_ended(ClientSession& session, SessionEnd why) {
  if (why == SessionEnd::slow_consumer) {
    ++counters_.dropped_slow;
    event(session.description() + " dropped: output queue passed " +
          std::to_string(settings_.max_pending_bytes_per_client) + " bytes (not reading)");
  }
  if (why == SessionEnd::idle_timeout) ++counters_.closed_idle;
  if (sessions_.erase(&session) != 0) admission_->release(user_of(session.peer()));
  client_count_.store(sessions_.size(), std::memory_order_relaxed);
}

void HealthServer::Impl::handle_framing_failure(ClientSession& session, FramingFailure failure) {
  if (failure == FramingFailure::oversized_request) {
    ++counters_.oversized_requests;
    session.send_and_close(
        error_line("request line longer than " + std::to_string(settings_.max_request_bytes) + " bytes; closing"),
        SessionEnd::oversized_request);
  } else if (failure == FramingFailure::idle_timeout) {
    session.send_and_close(
        closing_error_line(protocol::kReasonIdle, "idle for " + duration_text(settings_.idle_timeout) +
                                                      ": no request and not watching; closing"),
        SessionEnd::idle_timeout);
  } else {
    ++counters_.timed_out_requests;
    session.send_and_close(error_line("request line not finished within " +
                                      std::to_string(settings_.partial_request_timeout.count()) + " ms; closing"),
                           SessionEnd::request_timeout);
  }
}

void HealthServer::Impl::handle_request_line(ClientSession& session, std::string_view line) {
  const auto parsed = parse_request_line(line);
  if (const auto* failure = std::get_if<RequestError>(&parsed)) {
    ++counters_.malformed_requests;
    session.send(error_line(failure->message));
    return;
  }
  if (const auto* request = std::get_if<Request>(&parsed)) {
    try {
      answer(session, *request);
    } catch (const std::exception& e) {
      // A provider that throws must not take the server down: the client gets the reason.
      session.send(error_line("internal error answering " + request_label(request->kind) + ": " + e.what()));
    }
  }
}

nlohmann::json HealthServer::Impl::watch_object(const WatchState& watch) const {
  return {{protocol::kClassKey, protocol::kClassWatch}, {"enable", watch.enabled}, {"epochs", watch.every_epochs}};
}

nlohmann::json HealthServer::Impl::server_object() const {
  return {{"clients", sessions_.size()},
          {"max_clients", settings_.max_clients},
          {"accepted", counters_.accepted},
          {"max_clients_per_user", settings_.max_clients_per_user},
          {"admin_reserve", settings_.admin_reserve},
          {"refused_full", counters_.refused_full},
          {"refused_per_user", counters_.refused_per_user},
          {"closed_idle", counters_.closed_idle},
          {"dropped_slow", counters_.dropped_slow},
          {"oversized_requests", counters_.oversized_requests},
          {"timed_out_requests", counters_.timed_out_requests},
          {"malformed_requests", counters_.malformed_requests},
          {"resets_refused", counters_.resets_refused}};
}

void HealthServer::Impl::answer(ClientSession& session, const Request& request) {
  switch (request.kind) {
    case RequestKind::version: session.send(version_line_); return;
    case RequestKind::health: session.send(line_of(provider_.health())); return;
    case RequestKind::stats: {
      nlohmann::json stats = provider_.stats();
      if (stats.is_object() && !stats.contains("server")) stats["server"] = server_object();
      session.send(line_of(stats));
      return;
    }
    case RequestKind::config: session.send(line_of(provider_.config())); return;
    case RequestKind::watch: {
      WatchState& watch = session.watch();
      bool send_current = false;
      if (const auto* args = std::get_if<WatchArguments>(&request.arguments)) {
        if (args->epochs) watch.every_epochs = *args->epochs;
        if (args->enable) {
          watch.enabled = *args->enable;
          send_current = *args->enable;
        }
      }
      if (!session.send(line_of(watch_object(watch)))) return;
      // A new watcher sees the present state at once instead of waiting for a change.
      if (send_current) session.send(line_of(provider_.health()));
      return;
    }
    case RequestKind::reset: {
      const int sensor = std::get<ResetArguments>(request.arguments).sensor;
      const auto decision = authoriser_->authorise(session.peer());
      if (!decision.allowed) {
        ++counters_.resets_refused;
        session.send(error_line("?RESET refused: " + decision.reason));
        return;
      }
      const ResetOutcome outcome = provider_.reset(sensor, session.peer());
      if (!outcome.ok) {
        session.send(error_line("?RESET sensor " + std::to_string(sensor) + ": " + outcome.message));
        return;
      }
      session.send(
          line_of({{protocol::kClassKey, protocol::kClassReset}, {"sensor", sensor}, {"message", outcome.message}}));
      return;
    }
  }
}

void HealthServer::Impl::publish(const nlohmann::json& health_object, bool changed, std::uint64_t epoch) {
  SharedLine line;  // serialised on first use: no watchers, no work
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    // Advance first: a send that drops a slow watcher erases that watcher's entry.
    const std::shared_ptr<ClientSession> session = it->second;
    ++it;
    const WatchState& watch = session->watch();
    if (!watch.enabled) continue;
    const bool due = changed || (watch.every_epochs != 0 && epoch % watch.every_epochs == 0);
    if (!due) continue;
    if (!line) line = line_of(health_object);
    session->send(line);
  }
}

bool HealthServer::Impl::wants_unchanged(std::uint64_t epoch) const {
  for (const auto& [key, session] : sessions_) {
    const WatchState& watch = session->watch();
    if (watch.enabled && watch.every_epochs != 0 && epoch % watch.every_epochs == 0) return true;
  }
  return false;
}

HealthServer::HealthServer(boost::asio::io_context& io, HealthServerSettings settings, HealthProvider& provider)
    : impl_(std::make_unique<Impl>(io, std::move(settings), provider)) {}

HealthServer::~HealthServer() = default;

void HealthServer::start() { impl_->start(); }
void HealthServer::stop() { impl_->stop(); }
void HealthServer::publish(const nlohmann::json& health_object, bool changed, std::uint64_t epoch) {
  impl_->publish(health_object, changed, epoch);
}
std::size_t HealthServer::client_count() const { return impl_->client_count(); }
bool HealthServer::wants_unchanged(std::uint64_t epoch) const { return impl_->wants_unchanged(epoch); }
HealthServerCounters HealthServer::counters() const { return impl_->counters(); }
std::optional<std::uint16_t> HealthServer::bound_tcp_port() const { return impl_->bound_tcp_port(); }
bool HealthServer::adopted_activation_fds() const { return impl_->adopted(); }

}  // namespace rimu::daemon
