// [socket], [recorder] and [daemon]: how rimud serves its results, records, and runs.
#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "daemon/config/config_steps.hpp"

namespace rimu::daemon {
namespace {

constexpr std::size_t kMaxUnixPathBytes = 107;  // sun_path holds 108 with the terminating NUL

// TOML has octal integers (0o660); a string "0660" is accepted too, as chmod spells it.
void read_socket_mode(const StrictTable& t, SocketConfig& s) {
  const toml::node* n = t.get("mode");
  if (n == nullptr) return;
  std::int64_t mode = -1;
  if (const auto* i = n->as_integer()) {
    mode = i->get();
  } else if (const auto* str = n->as_string()) {
    const std::string& text = str->get();
    char* end = nullptr;
    const long parsed = std::strtol(text.c_str(), &end, 8);
    if (!text.empty() && end != nullptr && *end == '\0') mode = parsed;
  } else {
    t.complain_about(*n, "mode", t.dialect().wrong_type("an octal integer (0o660) or string (\"0660\")", n->type()));
    mode = static_cast<std::int64_t>(s.mode);
  }
  if (mode < 0 || mode > 0777) {
    t.complain_about(*n, "mode", "is not a permission mode (0 to 0o777)");
  } else {
    s.mode = static_cast<unsigned>(mode);
  }
}

void read_socket(const StrictTable& root, DaemonConfig& c) {
  const std::optional<StrictTable> t = child_table(root, "socket");
  if (!t) return;
  SocketConfig& s = c.socket;
  t->allow_only({"enabled", "path", "mode", "group", "tcp_port", "admin_groups", "max_clients", "max_clients_per_user",
                 "admin_reserve", "idle_timeout_s"});
  assign_if(s.enabled, t->boolean("enabled"));
  if (assign_if(s.path, t->string("path"))) {
    if (s.path.empty() || s.path.size() > kMaxUnixPathBytes || s.path.find('\0') != std::string::npos) {
      t->complain_about(
          *t->get("path"), "path",
          "'" + s.path + "' is not a usable Unix socket path (1 to " + std::to_string(kMaxUnixPathBytes) + " bytes)");
    }
  }
  read_socket_mode(*t, s);
  assign_if(s.group, t->string("group"));
  assign_if(s.tcp_port, t->integer("tcp_port", 0, 65535));
  if (std::optional<std::vector<std::string>> groups = t->string_list("admin_groups")) {
    s.admin_groups = std::move(*groups);
  }
  assign_if(s.max_clients, t->integer("max_clients", 1, 65536));
  // Unset, the per-user limit and the reserve follow a smaller max_clients (an eighth of it
  // for the reserve), so that a small max_clients alone never shuts every user out.
  if (!assign_if(s.max_clients_per_user, t->integer("max_clients_per_user", 1, 65536))) {
    s.max_clients_per_user = std::min(kDefaultMaxClientsPerUser, s.max_clients);
  }
  const toml::node* reserve = t->get("admin_reserve");
  if (!assign_if(s.admin_reserve, t->integer("admin_reserve", 0, 65535))) {
    s.admin_reserve = std::min(kDefaultAdminReserve, s.max_clients / 8);
  } else if (reserve != nullptr && s.admin_reserve >= s.max_clients) {
    t->complain_about(*reserve, "admin_reserve",
                      std::to_string(s.admin_reserve) + " is not below max_clients (" + std::to_string(s.max_clients) +
                          "): no unprivileged client could connect");
  }
  assign_if(s.idle_timeout_s, t->integer("idle_timeout_s", 1, kMaxIdleTimeout_s));
}

void read_recorder(const StrictTable& root, DaemonConfig& c) {
  const std::optional<StrictTable> t = child_table(root, "recorder");
  if (!t) return;
  RecorderConfig& r = c.recorder;
  t->allow_only({"enabled", "frames_path", "frames_max_bytes", "frames_keep", "journal_path", "flush_interval_ms"});
  assign_if(r.enabled, t->boolean("enabled"));
  assign_if(r.frames_path, t->string("frames_path"));
  assign_if(r.frames_max_bytes, t->integer("frames_max_bytes", 4096, std::int64_t{1} << 40));
  assign_if(r.frames_keep, t->integer("frames_keep", 1, 1000));
  assign_if(r.journal_path, t->string("journal_path"));
  assign_if(r.flush_interval_ms, t->integer("flush_interval_ms", 1, kMaxFlushInterval_ms));
  if (r.enabled && r.frames_path.empty() && r.journal_path.empty()) {
    t->complain_at(t->line(), "", "enabled, but frames_path and journal_path are both empty");
  }
}

// "host:port" with the host a loopback literal ("[::1]:port" for IPv6): the endpoint has no
// authentication, so it is never reachable from another machine.
void read_metrics(const StrictTable& root, DaemonConfig& c) {
  const std::optional<StrictTable> t = child_table(root, "metrics");
  if (!t) return;
  t->allow_only({"listen"});
  std::string listen;
  if (!assign_if(listen, t->string("listen")) || listen.empty()) return;
  const auto refuse = [&](const std::string& why) {
    t->complain_about(*t->get("listen"), "listen", "'" + listen + "' " + why);
  };
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size()) {
    refuse("has no port: write \"127.0.0.1:9464\" or \"[::1]:9464\"");
    return;
  }
  std::string host = listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string::npos) {
    refuse("is ambiguous: an IPv6 address takes brackets, \"[::1]:9464\"");
    return;
  }
  const std::string port_text = listen.substr(colon + 1);
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.find_first_not_of("0123456789") != std::string::npos || end == nullptr || *end != '\0' || port < 0 ||
      port > 65535) {
    refuse("has no port number 0 .. 65535 after the last ':'");
    return;
  }
  in_addr v4{};
  in6_addr v6{};
  const bool is_v4 = ::inet_pton(AF_INET, host.c_str(), &v4) == 1;
  const bool is_v6 = !is_v4 && ::inet_pton(AF_INET6, host.c_str(), &v6) == 1;
  if (!is_v4 && !is_v6) {
    refuse("is not a numeric address and port (a loopback address: 127.0.0.1 or [::1])");
    return;
  }
  const bool loopback = is_v4 ? (ntohl(v4.s_addr) >> 24) == 127 : std::memcmp(&v6, &in6addr_loopback, sizeof v6) == 0;
  if (!loopback) {
    refuse("is not a loopback address (127.0.0.0/8 or [::1]): the metrics endpoint has no authentication");
    return;
  }
  c.metrics.listen = listen;
  c.metrics.address = host;
  c.metrics.port = static_cast<std::uint16_t>(port);
}

void read_daemon(const StrictTable& root, DaemonConfig& c) {
  const std::optional<StrictTable> t = child_table(root, "daemon");
  if (!t) return;
  t->allow_only({"user"});
  assign_if(c.user, t->string("user"));
}

}  // namespace

void read_service_settings(const StrictTable& root, DaemonConfig& c) {
  read_socket(root, c);
  read_recorder(root, c);
  read_metrics(root, c);
  read_daemon(root, c);
}

}  // namespace rimu::daemon
