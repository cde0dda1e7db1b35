#pragma once
// The two text formats of the /metrics page and which one a request's Accept header asks for.

#include <cstdint>
#include <string_view>

namespace rimu::daemon::metrics {

enum class TextFormat : std::uint8_t {
  openmetrics,      // application/openmetrics-text; version=1.0.0: UNIT lines, counters named without _total, # EOF
  prometheus_0_0_4  // text/plain; version=0.0.4: what promtool and older scrapers read
};

// OpenMetrics when the Accept header names application/openmetrics-text (Prometheus asks
// for it first), the 0.0.4 text otherwise (curl, browsers, `promtool check metrics`).
TextFormat negotiate_format(std::string_view accept_header);
std::string_view content_type(TextFormat format);

}  // namespace rimu::daemon::metrics
