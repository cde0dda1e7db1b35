// The health socket: a gpsd-style line protocol (docs/protocol.md is the contract).
// daemon-core implements HealthProvider and calls publish() after every epoch; everything
// about sockets, framing, limits and authorisation lives behind this header.
//
// Build: library rimu_health_server (this header, daemon/server/CMakeLists.txt); the systemd
// and privilege code is daemon/service/ (rimu_service), the client tools/rimuctl/.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <nlohmann/json.hpp>

#include "daemon/protocol/health_protocol.hpp"

namespace rimu::daemon {

// SO_PEERCRED of a Unix-socket peer; known=false for TCP peers (they are never admins).
struct PeerCredentials {
  pid_t pid;
  uid_t uid;
  gid_t gid;
  bool known;
};

struct ResetOutcome {
  bool ok;
  std::string message;  // ERROR message when !ok, acknowledgement text when ok
};

// Implemented by daemon-core: the server asks it for the current objects.
// All calls happen on the io_context thread that runs the server.
class HealthProvider {
 public:
  virtual ~HealthProvider() = default;
  virtual nlohmann::json health() = 0;  // a complete HEALTH object (class "HEALTH")
  virtual nlohmann::json stats() = 0;   // a complete STATS object (class "STATS")
  virtual nlohmann::json config() = 0;  // a complete CONFIG object (class "CONFIG")
  // Called only after the server has authorised the peer (uid 0 or admin group member)
  // and checked 1 <= sensor_id_1based; the provider may still refuse (e.g. no such sensor).
  virtual ResetOutcome reset(int sensor_id_1based, const PeerCredentials& peer) = 0;
};

struct HealthServerSettings {
  std::string unix_path = protocol::kDefaultSocketPath;
  unsigned unix_mode = 0660;
  std::string unix_group;                 // empty = process group
  std::optional<std::uint16_t> tcp_port;  // loopback only (127.0.0.1 and ::1); off by default
  std::vector<std::string> admin_groups;  // ?RESET allowed for uid 0 and members of these
  std::size_t max_clients = 256;
  std::size_t max_request_bytes = protocol::kDefaultMaxRequestBytes;
  std::size_t max_pending_bytes_per_client = protocol::kDefaultMaxPendingBytesPerClient;
  std::string release;  // VERSION.release

  // Additions beyond the agreed interface (defaulted, so existing initialisers still compile):
  // a request line begun but not finished within this time gets an ERROR and is closed,
  // so a client cannot pin a slot and a line buffer by trickling bytes.
  std::chrono::milliseconds partial_request_timeout{10'000};
  // Told about dropped and refused clients (one line of text each); null = silent.
  std::function<void(const std::string&)> on_event;
  // No lockout (issue 17): a client neither watching nor sending anything for this long gets
  // an ERROR and is closed (0: never); one unprivileged uid (all TCP peers count as one
  // user, "tcp") holds at most max_clients_per_user sessions; the last admin_reserve of
  // max_clients are only for uid 0 and admin group members. See client_admission.hpp.
  std::chrono::milliseconds idle_timeout{0};
  std::size_t max_clients_per_user = 256;
  std::size_t admin_reserve = 0;
};

// What the server itself has seen; also merged into every STATS reply as "server".
struct HealthServerCounters {
  std::uint64_t accepted = 0;          // connections that got a session
  std::uint64_t refused_full = 0;      // turned away at max_clients, or at the admin reserve
  std::uint64_t refused_per_user = 0;  // turned away at max_clients_per_user
  std::uint64_t closed_idle = 0;       // closed after idle_timeout without a byte, not watching
  std::uint64_t dropped_slow = 0;      // output queue passed max_pending_bytes_per_client
  std::uint64_t oversized_requests = 0;
  std::uint64_t timed_out_requests = 0;
  std::uint64_t malformed_requests = 0;  // unknown, unparsable or invalid arguments
  std::uint64_t resets_refused = 0;      // ?RESET from a peer that is not authorised
};

class HealthServer {
 public:
  HealthServer(boost::asio::io_context& io, HealthServerSettings settings, HealthProvider& provider);
  ~HealthServer();
  HealthServer(const HealthServer&) = delete;
  HealthServer& operator=(const HealthServer&) = delete;

  // Binds/listens, or adopts listening fds passed by systemd (sd_listen_fds: a Unix stream
  // fd is used instead of binding unix_path; a TCP fd instead of tcp_port), then starts
  // accepting. Throws std::system_error naming the path (or port) on failure.
  void start();
  // Closes listeners and all clients; removes the socket file if this server bound it.
  void stop();

  // Called by the pipeline (on the io_context thread) after every epoch: `changed` = health
  // changed this epoch; watchers get `health_object` if changed or if their "epochs":N
  // cadence is due (epoch % N == 0). The object is serialised once, shared by all watchers.
  void publish(const nlohmann::json& health_object, bool changed, std::uint64_t epoch);

  std::size_t client_count() const;  // safe from any thread
  // Whether a watcher would take an unchanged epoch's object: the caller builds one only
  // then (a replay at --speed max has a million epochs an hour, idle clients none of them).
  // io_context thread only.
  bool wants_unchanged(std::uint64_t epoch) const;

  // Additions beyond the agreed interface:
  HealthServerCounters counters() const;  // io_context thread only
  // The loopback port actually bound (tcp_port 0 picks one); nullopt when TCP is off.
  std::optional<std::uint16_t> bound_tcp_port() const;
  bool adopted_activation_fds() const;  // true when start() took sockets from systemd

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rimu::daemon
