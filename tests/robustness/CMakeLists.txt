# Robustness tests (docs/robustness.md): bad inputs and faults the daemon handles, for the
# rows whose component had no test of its own: the pipeline, the recorder on a full disk, the
# server's connect/close and fuzz findings, the configuration's layer checks, and through the
# real binary: the end of time, and the live daemon on a FIFO bus (SIGXFSZ under a file-size
# limit, SIGHUP re-reads, the sockets it listens on; a stderr pipe with no reader, SIGTERM while the
# configuration loads, the final HEALTH after SIGTERM; 300 idle clients: no lockout, via rimuctl). rimu_server_test_support comes from
# tests/server and rimu_daemon_test_support from tests/daemon.
rimud_add_gtest(robustness_test
  SOURCES pipeline_faults_test.cpp recorder_full_disk_test.cpp connect_close_test.cpp fuzz_findings_test.cpp
          end_of_time_test.cpp rimud_signals_test.cpp rimud_lockout_test.cpp
          config_layer_checks_test.cpp clock_step_test.cpp
  LIBS rimu_daemon_pipeline rimu_candump rimu_server_test_support rimu_transport_codec rimu_transport rimu_replay
       rimu_daemon_test_support rimu_alignment rimu_fdi
  LABELS robustness)
target_compile_definitions(robustness_test PRIVATE RIMUD_BINARY="$<TARGET_FILE:rimud>"
                                                   RIMUCTL_BINARY="$<TARGET_FILE:rimuctl>")
add_dependencies(robustness_test rimud rimuctl)
