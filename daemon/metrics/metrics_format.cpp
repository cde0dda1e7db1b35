#include "daemon/metrics/metrics_format.hpp"

namespace rimu::daemon::metrics {

TextFormat negotiate_format(std::string_view accept_header) {
  return accept_header.find("application/openmetrics-text") != std::string_view::npos ? TextFormat::openmetrics
                                                                                      : TextFormat::prometheus_0_0_4;
}

std::string_view content_type(TextFormat format) {
  return format == TextFormat::openmetrics ? "application/openmetrics-text; version=1.0.0; charset=utf-8"
                                           : "text/plain; version=0.0.4; charset=utf-8";
}

}  // namespace rimu::daemon::metrics
