# rimud: configuration, JSON, recorder, pipeline, and end to end through the real binary.
find_package(nlohmann_json 3 REQUIRED)

# The real binary from a test: a child process, a line client, files; and the live rig (rimud on
# a FIFO bus) that the daemon's and the robustness live tests share.
add_library(rimu_daemon_test_support STATIC rimud_process.cpp live_rimud_rig.cpp)
target_link_libraries(rimu_daemon_test_support PUBLIC nlohmann_json::nlohmann_json GTest::gtest PRIVATE rimud_warnings)
target_compile_definitions(rimu_daemon_test_support PRIVATE RIMUD_BINARY="$<TARGET_FILE:rimud>")

# The configuration and its strict TOML reader, the recorder's files (rotation, flush, reopen,
# unopenable paths, candump read-back), and the binary: --check-config, exit statuses, replay
# output, malformed lines, journal replay, a replay serving the socket, the live daemon on a
# FIFO virtual source (signals, recorder, socket); schema/enums.schema.json against the code's names.
rimud_add_gtest(daemon_test
  SOURCES config_test.cpp strict_toml_test.cpp setting_keys_test.cpp recorder_test.cpp playback_pacer_test.cpp
          stderr_writer_test.cpp rimud_cli_test.cpp rimud_live_test.cpp schema_enums_test.cpp real_logs_test.cpp
          health_journal_test.cpp config_reload_test.cpp health_semantics_replay_test.cpp
  LIBS rimu_daemon_config rimu_strict_toml rimu_daemon_pipeline rimu_daemon_test_support rimu_candump
       rimu_transport rimu_replay rimu_service rimu_daemon_app
  LABELS daemon)
# Other people's logs (real-data/README.md): CI has shared/ beside the clone, so ../shared.
set(RIMU_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/real-data" CACHE PATH
    "the real-data folder of shared/ (candump/ logs the replay tests read)")
target_compile_definitions(daemon_test PRIVATE
  RIMUD_BINARY="$<TARGET_FILE:rimud>" RIMUD_SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log"
  RIMU_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schema" RIMU_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
  RIMU_REAL_DATA_DIR="${RIMU_REAL_DATA_DIR}"
  RIMUD_CATALOG="${PROJECT_SOURCE_DIR}/systemd/rimud.catalog")
add_dependencies(daemon_test rimud)

# The setup check (issue 18 item 3): SetupCheck on frames made here, the unit hints, and the
# issue's setup mistakes end to end on rimu-sim logs replayed by the real binary.
rimud_add_gtest(daemon_setup_test
  SOURCES setup_check_test.cpp setup_replay_test.cpp setup_live_test.cpp
  LIBS rimu_daemon_config rimu_daemon_pipeline rimu_daemon_test_support rimu_transport rimu_replay
  LABELS daemon)
target_compile_definitions(daemon_setup_test PRIVATE
  RIMUD_BINARY="$<TARGET_FILE:rimud>" RIMU_SIM_BINARY="$<TARGET_FILE:rimu-sim>"
  RIMUD_SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")
add_dependencies(daemon_setup_test rimud rimu-sim)

# End to end through `rimud --replay`: one check per scenario of rimu-sim's library, each
# requiring the fixture that generates its log and truth (tests/scenarios/).
include(${PROJECT_SOURCE_DIR}/tests/scenarios/scenarios.cmake)
add_executable(daemon_scenario_replay_check scenario_replay_check.cpp)
target_link_libraries(daemon_scenario_replay_check PRIVATE rimu_daemon_test_support rimu_daemon_pipeline
                      GTest::gtest Eigen3::Eigen rimud_warnings)
target_compile_options(daemon_scenario_replay_check PRIVATE ${RIMUD_TEST_COMPILE_OPTIONS})
target_precompile_headers(daemon_scenario_replay_check REUSE_FROM rimud_test_pch)
set(work ${CMAKE_CURRENT_BINARY_DIR}/scenario_configs)
file(MAKE_DIRECTORY ${work})
foreach(name IN LISTS RIMU_SCENARIOS)
  rimu_scenario_outputs(${name} log truth slcan)
  add_test(NAME daemon.replay.${name}
    COMMAND daemon_scenario_replay_check $<TARGET_FILE:rimud> ${log} ${truth} ${work})
  # Also the fixture rimu_replay_<name>: its output, saved in ${work}, is what tests/schema validates.
  set_tests_properties(daemon.replay.${name} PROPERTIES
    FIXTURES_REQUIRED rimu_scenario_${name} FIXTURES_SETUP rimu_replay_${name} LABELS "daemon;e2e" TIMEOUT 120)
endforeach()

# The committed sample log: it replays to its truth, and it is what its scenario generates.
set(samples ${PROJECT_SOURCE_DIR}/daemon/samples)
add_test(NAME daemon.sample.replay
  COMMAND daemon_scenario_replay_check $<TARGET_FILE:rimud> ${samples}/sample.log ${samples}/sample.truth.json
          ${CMAKE_CURRENT_BINARY_DIR}/scenario_configs)
add_test(NAME daemon.sample.regenerates
  COMMAND sh -c "\"$1\" \"$2/sample.toml\" -o \"$3/sample.log\" && cmp \"$3/sample.log\" \"$2/sample.log\""
          sh $<TARGET_FILE:rimu-sim> ${samples} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(daemon.sample.replay daemon.sample.regenerates PROPERTIES LABELS "daemon;e2e" TIMEOUT 60)
set_tests_properties(daemon.sample.replay PROPERTIES FIXTURES_SETUP rimu_replay_sample)
# Where daemon.replay.<name> and daemon.sample.replay leave the replays' outputs (tests/schema).
set(RIMU_REPLAY_OUTPUT_DIR ${work} PARENT_SCOPE)

# `rimud --check-config` on broken configurations: every message word for word, with its line
# and exit status (tests/check_messages.py; --record rewrites the file from the binary).
add_test(NAME daemon.check_config_messages
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/check_messages.py
          ${CMAKE_CURRENT_SOURCE_DIR}/check_config_messages.txt $<TARGET_FILE:rimud> --check-config {})
set_tests_properties(daemon.check_config_messages PROPERTIES LABELS daemon TIMEOUT 120)
