# Robustness tests (docs/robustness.md): bad inputs and faults the daemon handles, for the
# rows whose component exists and had no test of its own. No daemon binary needed.
rimud_add_gtest(robustness_pipeline_test
  SOURCES pipeline_faults_test.cpp
  LIBS rimu_daemon_pipeline
  LABELS robustness)
rimud_add_gtest(robustness_recorder_test
  SOURCES recorder_full_disk_test.cpp
  LIBS rimu_daemon_pipeline rimu_candump
  LABELS robustness)
rimud_add_gtest(robustness_server_test
  SOURCES connect_close_test.cpp fuzz_findings_test.cpp
  LIBS rimu_server_test_support rimu_transport_codec
  LABELS robustness)

# Through the real binary as well as the libraries (the binary and its test support come
# from daemon/ and tests/daemon, added before this folder).
rimud_add_gtest(robustness_rimud_test
  SOURCES end_of_time_test.cpp
  LIBS rimu_daemon_test_support rimu_alignment rimu_transport_codec rimu_candump
  LABELS robustness)
target_compile_definitions(robustness_rimud_test PRIVATE RIMUD_BINARY="$<TARGET_FILE:rimud>")
add_dependencies(robustness_rimud_test rimud)
# The live daemon on a FIFO bus: SIGXFSZ under a file-size limit, SIGHUP re-reads, the
# sockets it listens on (about 6 s).
rimud_add_gtest(robustness_rimud_live_test
  SOURCES rimud_signals_test.cpp
  LIBS rimu_daemon_test_support rimu_replay rimu_transport rimu_transport_codec rimu_fdi
  LABELS robustness)
target_compile_definitions(robustness_rimud_live_test PRIVATE RIMUD_BINARY="$<TARGET_FILE:rimud>")
add_dependencies(robustness_rimud_live_test rimud)
rimud_add_gtest(robustness_config_test
  SOURCES config_layer_checks_test.cpp
  LIBS rimu_daemon_pipeline
  LABELS robustness)
