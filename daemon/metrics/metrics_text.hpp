#pragma once
// The /metrics page: the pipeline's state as OpenMetrics 1.0 text (or the Prometheus 0.0.4
// text format a client's Accept asks for). Pure: a pipeline and the endpoint's own counters
// in, text out; no I/O, no clock. docs/daemon.md ("Metrics") lists kMetricFamilies, and a
// test keeps the two equal.
//
// Cost: linear in sensors + sources + histogram buckets; the output string is reused, so a
// scrape allocates only while the page grows past its previous size.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "daemon/metrics/endpoint_counters.hpp"
#include "daemon/metrics/metrics_format.hpp"
#include "daemon/pipeline/pipeline.hpp"

namespace rimu::daemon::metrics {

enum class MetricType : std::uint8_t { counter, gauge, histogram, info };
std::string_view to_string(MetricType type);

// One family as OpenMetrics names it (a counter's samples add _total, an info's add _info).
struct MetricFamily {
  std::string_view name;
  MetricType type;
  std::string_view unit;    // empty: none; else the name ends with _<unit>
  std::string_view labels;  // the label names, comma-separated, for the docs
  std::string_view help;
};

std::span<const MetricFamily> metric_families();

struct BuildInfo {
  std::string_view version;
};

// Replaces out with the page.
void render(const Pipeline& pipeline, const BuildInfo& build, const EndpointCounters& endpoint, TextFormat format,
            std::string& out);

}  // namespace rimu::daemon::metrics
