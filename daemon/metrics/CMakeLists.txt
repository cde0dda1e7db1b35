# The Prometheus / OpenMetrics endpoint (docs/daemon.md, "Metrics"): the pure page renderer,
# the request reader (fuzzed: tests/fuzz) and the HTTP server on the daemon's io_context.
add_library(rimu_metrics STATIC
  metrics_format.cpp
  metrics_text.cpp
  metrics_request.cpp
  metrics_server.cpp)
target_include_directories(rimu_metrics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_metrics
  PUBLIC rimu_daemon_pipeline Boost::headers Threads::Threads
  PRIVATE rimud_warnings)
