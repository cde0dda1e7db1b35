# The metrics endpoint (daemon/metrics/): the renderer white-box (page structure, a replayed
# fault, docs/daemon.md's metric list against the page), the request reader, the server over
# real loopback TCP (limits, slowloris, connection limit).
rimud_add_gtest(metrics_test
  SOURCES metrics_text_test.cpp metrics_request_test.cpp metrics_server_test.cpp
  LIBS rimu_metrics rimu_candump rimu_daemon_config
  LABELS metrics)
target_compile_definitions(metrics_test PRIVATE
  RIMU_DAEMON_DOC="${PROJECT_SOURCE_DIR}/docs/daemon.md" RIMUD_SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")
