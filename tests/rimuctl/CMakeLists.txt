# The renderings directly (and the gnuplot quoting they share with rimu-cal), and the rimuctl
# executable against a running HealthServer (scripted provider) on a real socket.
rimud_add_gtest(rimuctl_test
  SOURCES health_report_test.cpp rimuctl_cli_test.cpp flight_report_test.cpp gnuplot_quoted_test.cpp
  LIBS rimu_rimuctl rimu_server_test_support rimu_daemon_test_support
  LABELS rimuctl)
# rimuctl report runs the real rimud and gnuplot (gnuplot-nox, scripts/install-deps.sh).
target_compile_definitions(rimuctl_test PRIVATE RIMUCTL_PATH="$<TARGET_FILE:rimuctl>" RIMUD_PATH="$<TARGET_FILE:rimud>"
  RIMU_ALIGN_PATH="$<TARGET_FILE:rimu-align>"
  SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")
add_dependencies(rimuctl_test rimuctl rimud rimu-align)
