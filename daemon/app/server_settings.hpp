#pragma once
// The health socket's settings from the configuration's [socket] table.

#include <chrono>
#include <iostream>
#include <string>

#include "daemon/config/daemon_config.hpp"
#include "daemon/server/health_server.hpp"

#ifndef RIMUD_VERSION
#define RIMUD_VERSION "unknown"
#endif

namespace rimu::daemon {

inline HealthServerSettings server_settings(const DaemonConfig& c) {
  HealthServerSettings s;
  s.unix_path = c.socket.path;
  s.unix_mode = c.socket.mode;
  s.unix_group = c.socket.group;
  if (c.socket.tcp_port != 0) s.tcp_port = c.socket.tcp_port;
  s.admin_groups = c.socket.admin_groups;
  s.max_clients = c.socket.max_clients;
  s.max_clients_per_user = c.socket.max_clients_per_user;
  s.admin_reserve = c.socket.admin_reserve;
  s.idle_timeout = std::chrono::seconds(c.socket.idle_timeout_s);
  s.release = RIMUD_VERSION;
  // Refused and dropped clients, failed accepts: an operator reads them in the journal.
  s.on_event = [](const std::string& text) { std::cerr << "rimud: health socket: " << text << std::endl; };
  return s;
}

// A replay serves only the Unix socket it is told to (--socket), never the configured TCP
// port: it must not collide with a live daemon on the same machine.
inline HealthServerSettings replay_server_settings(const DaemonConfig& c, const std::string& path) {
  HealthServerSettings s = server_settings(c);
  s.unix_path = path;
  s.tcp_port.reset();
  return s;
}

}  // namespace rimu::daemon
