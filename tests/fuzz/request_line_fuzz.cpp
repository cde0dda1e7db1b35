// Fuzz target: what a health-socket client sends (daemon/server/request_line*.hpp). The
// bytes are split into lines by the RequestLineAssembler, in chunks as reads would deliver
// them, and each line is parsed. Nothing may throw; every error must carry a message that
// the server can send as JSON; a line is never longer than the bound; and chunking never
// changes what the lines are.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/server/request_line.hpp"
#include "daemon/server/request_line_assembler.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using rimu::daemon::ParsedRequest;
using rimu::daemon::Request;
using rimu::daemon::RequestError;
using rimu::daemon::RequestKind;
using rimu::daemon::RequestLineAssembler;

void check_parsed(std::string_view line, const ParsedRequest& parsed) {
  if (const auto* e = std::get_if<RequestError>(&parsed)) {
    RIMU_FUZZ_CHECK(!e->message.empty(), "error without a message");
    // Bounded whatever the line: client text is echoed as a short excerpt (40 bytes; 200 of
    // a JSON parse error, which quotes the token as nlohmann-json spells it, "<U+000A>" for
    // each control character: unbounded, that was 8x the line, docs/robustness.md, findings).
    RIMU_FUZZ_CHECK(e->message.size() <= 320, "error message of %zu bytes for a %zu-byte line", e->message.size(),
                    line.size());
    // As the server sends it (health_server.cpp): it must serialise.
    const std::string sent = nlohmann::json{{"class", "ERROR"}, {"message", e->message}}.dump(
        -1, ' ', false, nlohmann::json::error_handler_t::replace);
    RIMU_FUZZ_CHECK(sent.find('\n') == std::string::npos, "ERROR object spans lines");
    return;
  }
  if (const auto* r = std::get_if<Request>(&parsed)) {
    RIMU_FUZZ_CHECK(line.find('?') != std::string_view::npos, "a request without '?'");
    if (r->kind == RequestKind::reset) {
      const auto* args = std::get_if<rimu::daemon::ResetArguments>(&r->arguments);
      RIMU_FUZZ_CHECK(args != nullptr && args->sensor >= 1, "RESET without a sensor >= 1");
    } else if (r->kind == RequestKind::watch) {
      RIMU_FUZZ_CHECK(!std::holds_alternative<rimu::daemon::ResetArguments>(r->arguments), "WATCH arguments");
    } else {
      RIMU_FUZZ_CHECK(std::holds_alternative<std::monostate>(r->arguments), "arguments on a plain request");
    }
  }
}

struct Split {
  std::vector<std::string> lines;
  RequestLineAssembler::Outcome last = RequestLineAssembler::Outcome::more;
};

template <typename ChunkSize>
Split split(std::string_view bytes, std::size_t max_line, ChunkSize&& chunk_size) {
  Split out;
  RequestLineAssembler assembler(max_line);
  for (std::size_t pos = 0; pos < bytes.size();) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - pos, chunk_size(pos));
    out.last = assembler.feed(bytes.substr(pos, n), [&](std::string_view line) {
      RIMU_FUZZ_CHECK(line.size() <= max_line, "line of %zu bytes past the %zu bound", line.size(), max_line);
      RIMU_FUZZ_CHECK(line.find('\n') == std::string_view::npos, "newline inside a line");
      out.lines.emplace_back(line);
      return true;
    });
    pos += n;
    if (out.last == RequestLineAssembler::Outcome::oversized) break;  // the server closes here
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);

  // Each line as a request, and the whole input as one line.
  check_parsed(bytes, rimu::daemon::parse_request_line(bytes));

  // A small bound too, so that fuzzer-sized inputs reach the oversized path.
  for (const std::size_t max_line : {std::size_t{4096}, std::size_t{64}}) {
    const Split whole = split(bytes, max_line, [&](std::size_t) { return bytes.size(); });
    const Split chunked = split(bytes, max_line, [&](std::size_t pos) { return 1 + data[pos] % 16U; });
    RIMU_FUZZ_CHECK(whole.lines == chunked.lines, "chunking changed the lines (%zu vs %zu)", whole.lines.size(),
                    chunked.lines.size());
    RIMU_FUZZ_CHECK(whole.last == chunked.last, "chunking changed the outcome");
    for (const std::string& line : whole.lines) check_parsed(line, rimu::daemon::parse_request_line(line));
  }
  return 0;
}
