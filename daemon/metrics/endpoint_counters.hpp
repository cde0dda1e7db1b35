#pragma once
// What the metrics endpoint counts of itself: the server fills it in, the page shows it.

#include <cstdint>

namespace rimu::daemon::metrics {

struct EndpointCounters {
  std::uint64_t scrapes = 0;
  std::uint64_t refused_over_limit = 0;  // connections closed at once: too many open
  std::uint64_t rejected_requests = 0;   // answered 4xx, or closed for size or time
};

}  // namespace rimu::daemon::metrics
