# The renderings directly, and the rimuctl executable against a running HealthServer (scripted
# provider) on a real socket.
rimud_add_gtest(rimuctl_test
  SOURCES health_report_test.cpp rimuctl_cli_test.cpp
  LIBS rimu_rimuctl rimu_server_test_support
  LABELS rimuctl)
target_compile_definitions(rimuctl_test PRIVATE RIMUCTL_PATH="$<TARGET_FILE:rimuctl>")
add_dependencies(rimuctl_test rimuctl)
