#pragma once
// The health socket's contract (docs/protocol.md) as constants: the server (daemon/server) and
// the client (rimuctl) speak the same version, class names and request words because both
// include this one header. Header-only and free of dependencies, so the client depends on the
// protocol and never on the server.

#include <cstddef>
#include <string>
#include <string_view>

namespace rimu::protocol {

// VERSION's proto_major and proto_minor (protocol.md "On connect"): a client refuses a major
// it does not know; a minor only adds.
inline constexpr int kProtoMajor = 1;
inline constexpr int kProtoMinor = 1;  // 1.1: HEALTH `detector`, `settling`, `warnings`, `fault_sigma`, `onset`, reason
                                       // `dynamics`; `method` is the parity method

// Where rimud listens and rimuctl connects unless told otherwise (protocol.md "Transport").
inline constexpr char kDefaultSocketPath[] = "/run/rimud/rimud.sock";

// Every object's "class" member (protocol.md "Objects").
inline constexpr char kClassKey[] = "class";
inline constexpr char kClassVersion[] = "VERSION";
inline constexpr char kClassHealth[] = "HEALTH";
inline constexpr char kClassStats[] = "STATS";
inline constexpr char kClassConfig[] = "CONFIG";
inline constexpr char kClassWatch[] = "WATCH";
inline constexpr char kClassReset[] = "RESET";
inline constexpr char kClassError[] = "ERROR";
// The "reason" of an ERROR after which rimud closes the connection: refused at connect
// (max_clients, max_clients_per_user or the admin reserve), or closed for idling.
inline constexpr char kReasonTooManyClients[] = "too_many_clients";
inline constexpr char kReasonIdle[] = "idle";

// Request words: a request is "?WORD;" or "?WORD=<JSON object>;" (protocol.md "Requests").
inline constexpr char kRequestMark = '?';
inline constexpr char kArgumentMark = '=';
inline constexpr char kRequestEnd = ';';
inline constexpr char kRequestVersion[] = "VERSION";
inline constexpr char kRequestHealth[] = "HEALTH";
inline constexpr char kRequestWatch[] = "WATCH";
inline constexpr char kRequestStats[] = "STATS";
inline constexpr char kRequestConfig[] = "CONFIG";
inline constexpr char kRequestReset[] = "RESET";

// A request line without its newline: "?WORD;" or, with arguments, "?WORD=<arguments>;".
inline std::string request_line(std::string_view word, std::string_view arguments = {}) {
  std::string line(1, kRequestMark);
  line += word;
  if (!arguments.empty()) {
    line += kArgumentMark;
    line += arguments;
  }
  line += kRequestEnd;
  return line;
}

// The server's default bounds (protocol.md "Limits"); both are settings of the server.
inline constexpr std::size_t kDefaultMaxRequestBytes = 4096;              // excluding the newline
inline constexpr std::size_t kDefaultMaxPendingBytesPerClient = 1 << 20;  // a watcher past this is dropped

}  // namespace rimu::protocol
