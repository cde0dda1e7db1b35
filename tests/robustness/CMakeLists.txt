# Robustness tests (docs/robustness.md): bad inputs and faults the daemon handles, for the
# rows whose component had no test of its own: the pipeline, the recorder on a full disk, the
# server's connect/close and fuzz findings, the configuration's layer checks, and through the
# real binary: the end of time, and the live daemon on a FIFO bus (SIGXFSZ under a file-size
# limit, SIGHUP re-reads, the sockets it listens on; a stderr pipe with no reader, SIGTERM while the
# configuration loads, the final HEALTH after SIGTERM; 300 idle clients: no lockout, via rimuctl; a replay from a FIFO
# filled in bursts answers every query). rimu_server_test_support comes from
# tests/server and rimu_daemon_test_support from tests/daemon.
rimud_add_gtest(robustness_test
  SOURCES pipeline_faults_test.cpp recorder_full_disk_test.cpp connect_close_test.cpp fuzz_findings_test.cpp
          end_of_time_test.cpp rimud_signals_test.cpp rimud_lockout_test.cpp
          config_layer_checks_test.cpp clock_step_test.cpp fifo_replay_test.cpp lagging_node_test.cpp
  LIBS rimu_daemon_pipeline rimu_candump rimu_server_test_support rimu_transport_codec rimu_transport rimu_replay
       rimu_daemon_test_support rimu_alignment rimu_fdi
  LABELS robustness)
target_compile_definitions(robustness_test PRIVATE RIMUD_BINARY="$<TARGET_FILE:rimud>"
                                                   RIMUCTL_BINARY="$<TARGET_FILE:rimuctl>"
                                                   RIMUD_SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")
add_dependencies(robustness_test rimud rimuctl)

# The soak run's short forms (scripts/soak.sh, scripts/soak-live.sh; docs/robustness.md "Soak
# run"): 240 s of a faulty flight in two segments (a node clock step between them) streamed
# into a replay with idle clients, and 12 s of the live daemon recording with rotations (16 KiB:
# ~20) while its FIFO's writer comes and goes. Each fails when any of the soak's checks fails.
add_test(NAME robustness.soak_replay_short
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/soak.sh ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR} 240 100 1)
add_test(NAME robustness.soak_live_short
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/soak-live.sh ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR} 12 1)
set_tests_properties(robustness.soak_replay_short PROPERTIES ENVIRONMENT SOAK_SEGMENT_S=120 LABELS robustness TIMEOUT 180)
set_tests_properties(robustness.soak_live_short PROPERTIES ENVIRONMENT SOAK_ROTATE_BYTES=16384 LABELS robustness TIMEOUT 180)
