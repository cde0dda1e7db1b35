#include "daemon/server/request_line.hpp"

#include <array>
#include <limits>
#include <utility>

#include "daemon/protocol/health_protocol.hpp"

namespace rimu::daemon {
namespace {

// Client text is echoed in ERROR messages: keep it short and printable so a hostile line
// cannot inject control characters or bloat the reply.
// Client text echoed in an ERROR stays short and printable, whatever the client sent.
constexpr std::size_t kMaxEcho = 40;
// nlohmann-json's parse errors quote the token read so far, spelling each control character
// as "<U+000A>" (8 bytes for 1): unbounded, a 4 KiB line gave a 32 KB ERROR.
constexpr std::size_t kMaxJsonErrorEcho = 200;

std::string printable_excerpt(std::string_view text, std::size_t max_bytes = kMaxEcho) {
  std::string out;
  for (char c : text.substr(0, max_bytes)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  if (text.size() > max_bytes) out += "...";
  return out;
}

std::string_view trim(std::string_view s) {
  constexpr std::string_view kSpace = " \t\r\n\f\v";
  const auto first = s.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(kSpace);
  return s.substr(first, last - first + 1);
}

struct NamedKind {
  std::string_view name;
  RequestKind kind;
};
constexpr std::array kKinds{
    NamedKind{protocol::kRequestVersion, RequestKind::version},
    NamedKind{protocol::kRequestHealth, RequestKind::health},
    NamedKind{protocol::kRequestWatch, RequestKind::watch},
    NamedKind{protocol::kRequestStats, RequestKind::stats},
    NamedKind{protocol::kRequestConfig, RequestKind::config},
    NamedKind{protocol::kRequestReset, RequestKind::reset},
};

std::optional<RequestKind> kind_named(std::string_view name) {
  for (const auto& k : kKinds) {
    if (k.name == name) return k.kind;
  }
  return std::nullopt;
}

RequestError error(std::string message) { return RequestError{std::move(message)}; }

std::variant<WatchArguments, RequestError> watch_arguments(const nlohmann::json& object) {
  WatchArguments args;
  for (const auto& [key, value] : object.items()) {
    if (key == "enable") {
      if (!value.is_boolean()) return error("?WATCH: \"enable\" must be true or false");
      args.enable = value.get<bool>();
    } else if (key == "epochs") {
      if (!value.is_number_integer()) return error("?WATCH: \"epochs\" must be an integer");
      if (value.is_number_unsigned()) {
        const auto n = value.get<std::uint64_t>();
        if (n > std::numeric_limits<std::uint32_t>::max()) {
          return error("?WATCH: \"epochs\" must be at most 4294967295");
        }
        args.epochs = static_cast<std::uint32_t>(n);
      } else {
        const auto n = value.get<std::int64_t>();
        if (n < 0) return error("?WATCH: \"epochs\" must not be negative");
        args.epochs = static_cast<std::uint32_t>(n);
      }
    } else {
      return error("?WATCH: unknown key \"" + printable_excerpt(key) + "\" (expected \"enable\", \"epochs\")");
    }
  }
  return args;
}

std::variant<ResetArguments, RequestError> reset_arguments(const nlohmann::json& object) {
  std::optional<int> sensor;
  for (const auto& [key, value] : object.items()) {
    if (key != "sensor") {
      return error("?RESET: unknown key \"" + printable_excerpt(key) + "\" (expected \"sensor\")");
    }
    if (!value.is_number_integer()) return error("?RESET: \"sensor\" must be an integer");
    // Unsigned and signed JSON integers are read separately so no value wraps on conversion.
    constexpr auto kIntMax = std::numeric_limits<int>::max();
    const bool in_range = value.is_number_unsigned()
                              ? value.get<std::uint64_t>() >= 1 && value.get<std::uint64_t>() <= std::uint64_t{kIntMax}
                              : value.get<std::int64_t>() >= 1 && value.get<std::int64_t>() <= std::int64_t{kIntMax};
    if (!in_range) {
      return error("?RESET: \"sensor\" " + value.dump() + " is not a sensor number (1-based)");
    }
    sensor = value.get<int>();
  }
  if (!sensor) return error("?RESET needs {\"sensor\":N}");
  return ResetArguments{*sensor};
}

}  // namespace

std::string_view request_word(RequestKind kind) {
  for (const auto& k : kKinds) {
    if (k.kind == kind) return k.name;
  }
  return {};
}

ParsedRequest parse_request_line(std::string_view line) {
  std::string_view text = trim(line);
  if (text.empty()) return EmptyLine{};
  if (text.front() != protocol::kRequestMark) {
    return error("not a request: \"" + printable_excerpt(text) + "\" (requests start with '?')");
  }
  const auto name_end = text.find_first_of("=;", 1);
  const std::string_view name =
      trim(text.substr(1, name_end == std::string_view::npos ? std::string_view::npos : name_end - 1));
  const auto kind = kind_named(name);
  if (!kind) return error("unknown request \"?" + printable_excerpt(name) + "\"");
  std::string label = "?";  // appended, not "?" + name: GCC 12 warns (-Wrestrict) on that falsely
  label += name;

  if (name_end == std::string_view::npos || text[name_end] == ';') {
    if (name_end != std::string_view::npos && !trim(text.substr(name_end + 1)).empty()) {
      return error(label + ": unexpected text after ';' (one request per line)");
    }
    if (*kind == RequestKind::reset) return error("?RESET needs {\"sensor\":N}");
    return Request{*kind, std::monostate{}};
  }

  std::string_view argument = trim(text.substr(name_end + 1));
  if (!argument.empty() && argument.back() == ';') argument = trim(argument.substr(0, argument.size() - 1));
  if (*kind != RequestKind::watch && *kind != RequestKind::reset) {
    return error(label + " takes no argument");
  }
  nlohmann::json object;
  try {
    object = nlohmann::json::parse(argument);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e999
    return error(label + ": argument is not valid JSON (" + printable_excerpt(e.what(), kMaxJsonErrorEcho) + ")");
  }
  if (!object.is_object()) return error(label + ": argument must be a JSON object");

  if (*kind == RequestKind::watch) {
    auto parsed = watch_arguments(object);
    if (auto* e = std::get_if<RequestError>(&parsed)) return *e;
    return Request{*kind, std::get<WatchArguments>(parsed)};
  }
  auto parsed = reset_arguments(object);
  if (auto* e = std::get_if<RequestError>(&parsed)) return *e;
  return Request{*kind, std::get<ResetArguments>(parsed)};
}

}  // namespace rimu::daemon
