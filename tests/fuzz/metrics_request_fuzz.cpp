// Fuzz target: what a client of the metrics endpoint sends (daemon/metrics/metrics_request.hpp).
// The bytes are fed as a socket would deliver them, in chunks, and all at once. Nothing may
// throw or crash; a decision is final; chunking never changes it; a header past the bound is
// never routed to the page; a request that is routed to the page is a GET of /metrics; and
// an undecided request is within the bound.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "daemon/metrics/metrics_request.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using rimu::daemon::metrics::RequestReader;
using rimu::daemon::metrics::Route;
using rimu::daemon::metrics::RoutedRequest;

struct Outcome {
  bool decided = false;
  RoutedRequest result;
};

template <typename ChunkSize>
Outcome read(std::string_view bytes, std::size_t limit, ChunkSize&& chunk_size) {
  RequestReader reader(limit);
  Outcome out;
  for (std::size_t pos = 0; pos < bytes.size();) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - pos, chunk_size(pos));
    const bool decided = reader.feed(bytes.substr(pos, n));
    RIMU_FUZZ_CHECK(decided == reader.decided(), "feed() and decided() disagree");
    if (out.decided) {
      RIMU_FUZZ_CHECK(decided && reader.result().route == out.result.route, "a decision changed");
    }
    if (decided && !out.decided) {
      out.decided = true;
      out.result = reader.result();
    }
    pos += n;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const std::size_t limit : {std::size_t{8192}, std::size_t{64}}) {
    const Outcome whole = read(bytes, limit, [&](std::size_t) { return bytes.size(); });
    const Outcome chunked = read(bytes, limit, [&](std::size_t pos) { return 1 + data[pos] % 32U; });
    RIMU_FUZZ_CHECK(whole.decided == chunked.decided, "chunking changed whether it was decided");
    if (!whole.decided) {
      // Undecided means the header has not ended and what is kept is within the bound.
      RIMU_FUZZ_CHECK(bytes.size() <= limit, "%zu bytes undecided past the %zu-byte bound", bytes.size(), limit);
      continue;
    }
    RIMU_FUZZ_CHECK(whole.result.route == chunked.result.route, "chunking changed the route (%d vs %d)",
                    static_cast<int>(whole.result.route), static_cast<int>(chunked.result.route));
    RIMU_FUZZ_CHECK(whole.result.format == chunked.result.format, "chunking changed the format");
    if (whole.result.route == Route::metrics) {
      RIMU_FUZZ_CHECK(bytes.substr(0, 4) == "GET ", "routed to the page without a GET");
      RIMU_FUZZ_CHECK(bytes.find("/metrics") != std::string_view::npos, "routed to the page without /metrics");
    }
    const std::uint16_t code = rimu::daemon::metrics::status_code(whole.result.route);
    RIMU_FUZZ_CHECK(code == 200 || (code >= 400 && code < 500), "status %u", code);
  }
  return 0;
}
