# The metrics endpoint (daemon/metrics/): the renderer white-box (page structure, a replayed
# fault, docs/daemon.md's metric list against the page), the request reader, the server over
# real loopback TCP (limits, slowloris, connection limit).
rimud_add_gtest(metrics_test
  SOURCES metrics_text_test.cpp metrics_request_test.cpp metrics_server_test.cpp
  LIBS rimu_metrics rimu_candump rimu_daemon_config
  LABELS metrics)
target_compile_definitions(metrics_test PRIVATE
  RIMU_DAEMON_DOC="${PROJECT_SOURCE_DIR}/docs/daemon.md" RIMUD_SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")

# A real Prometheus (Debian's prometheus, on loopback, temp config and storage) scraping
# `rimud --replay` of the bundled sample (a bias step on node 3) at speed 1, PromQL through its
# HTTP API, and `promtool check metrics` on the page. About 20 s, mostly waiting: 5 s for
# Prometheus' discovery to hand the target over, 12 s of replay.
add_test(NAME metrics.prometheus_scrape
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/prometheus_scrape_test.py $<TARGET_FILE:rimud>
          ${PROJECT_SOURCE_DIR}/daemon/samples/sample.log)
set_tests_properties(metrics.prometheus_scrape PROPERTIES LABELS metrics TIMEOUT 180)

# The example alerting rules (docs/examples/rimud-alerts.yml): promtool's syntax check and its
# unit tests (rimud-alerts.test.yml).
add_test(NAME metrics.alert_rules.check
  COMMAND promtool check rules ${PROJECT_SOURCE_DIR}/docs/examples/rimud-alerts.yml)
add_test(NAME metrics.alert_rules.test
  COMMAND promtool test rules rimud-alerts.test.yml
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(metrics.alert_rules.check metrics.alert_rules.test PROPERTIES LABELS metrics TIMEOUT 60)
