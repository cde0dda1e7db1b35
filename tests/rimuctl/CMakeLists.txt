# The renderings, directly.
rimud_add_gtest(rimuctl_report_test
  SOURCES health_report_test.cpp
  LIBS rimu_rimuctl
  LABELS rimuctl)

# The rimuctl executable against a running HealthServer (scripted provider) on a real socket.
rimud_add_gtest(rimuctl_cli_test
  SOURCES rimuctl_cli_test.cpp
  LIBS rimu_server_test_support
  LABELS rimuctl)
target_compile_definitions(rimuctl_cli_test PRIVATE RIMUCTL_PATH="$<TARGET_FILE:rimuctl>")
add_dependencies(rimuctl_cli_test rimuctl)
