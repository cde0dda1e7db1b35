// One client request line of the health protocol (docs/protocol.md, "Framing"): `?NAME;` or
// `?NAME=<json object>;`. Pure: no I/O, so the grammar and its error messages are tested
// without sockets.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

namespace rimu::daemon {

enum class RequestKind { version, health, watch, stats, config, reset };

struct WatchArguments {
  std::optional<bool> enable;           // absent = unchanged
  std::optional<std::uint32_t> epochs;  // absent = unchanged; 0 = only on change
};

struct ResetArguments {
  int sensor = 0;  // 1-based; >= 1 checked here, the upper bound by the daemon
};

struct Request {
  RequestKind kind;
  std::variant<std::monostate, WatchArguments, ResetArguments> arguments;
};

struct EmptyLine {};  // ignored, as gpsd ignores it

struct RequestError {
  std::string message;  // names the request, key or value that was wrong
};

using ParsedRequest = std::variant<Request, EmptyLine, RequestError>;

ParsedRequest parse_request_line(std::string_view line);

// The word that names the request in a line ("HEALTH" for ?HEALTH).
std::string_view request_word(RequestKind kind);

}  // namespace rimu::daemon
