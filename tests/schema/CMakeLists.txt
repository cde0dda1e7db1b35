# schema/ against what rimud emits, with Debian's python3-jsonschema (Draft202012Validator) on
# Debian's interpreter:
#   schema.scenario_outputs: every line every scenario's replay printed (saved by
#     daemon.replay.<name> and daemon.sample.replay, the fixtures rimu_replay_<name>: no second
#     replay), through validate_lines.py;
#   schema.scenario_replies: each of those replays again, held on a socket: its HEALTH, STATS,
#     CONFIG and WATCH replies (scenario_replies.py; the configurations are daemon.replay's);
#   schema.emitted_objects: every socket reply class (replay, journal playback, live daemon with
#     its recorder), a WATCH stream, and the same objects with a field added, removed or
#     mistyped, which must fail (test_schema.py).
include(${PROJECT_SOURCE_DIR}/tests/scenarios/scenarios.cmake)
if(NOT RIMU_REPLAY_OUTPUT_DIR)
  message(FATAL_ERROR "tests/schema: RIMU_REPLAY_OUTPUT_DIR unset (tests/daemon must come first)")
endif()
set(replay_outputs)
set(replay_fixtures)
set(replay_names)
foreach(name IN LISTS RIMU_SCENARIOS ITEMS sample)
  list(APPEND replay_outputs ${RIMU_REPLAY_OUTPUT_DIR}/${name}.health.jsonl)
  list(APPEND replay_fixtures rimu_replay_${name})
  list(APPEND replay_names ${name})
endforeach()
list(TRANSFORM replay_names REPLACE "^sample$" "sample=${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")
set(schema_env "RIMU_SCHEMA_DIR=${PROJECT_SOURCE_DIR}/schema" "PYTHONDONTWRITEBYTECODE=1")

add_test(NAME schema.scenario_outputs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validate_lines.py ${replay_outputs})
set_tests_properties(schema.scenario_outputs PROPERTIES
  FIXTURES_REQUIRED "${replay_fixtures}" LABELS "schema;e2e" TIMEOUT 120 ENVIRONMENT "${schema_env}")

add_test(NAME schema.emitted_objects
  COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_schema.py" -v)
set_tests_properties(schema.emitted_objects PROPERTIES
  LABELS "schema;e2e" TIMEOUT 180
  ENVIRONMENT "${schema_env};PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${PROJECT_SOURCE_DIR}/tests/python;RIMUD_BINARY=$<TARGET_FILE:rimud>;RIMU_SAMPLE_LOG=${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")

add_test(NAME schema.scenario_replies
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scenario_replies.py ${RIMU_SCENARIO_OUTPUT_DIR} ${RIMU_REPLAY_OUTPUT_DIR} ${replay_names})
set_tests_properties(schema.scenario_replies PROPERTIES
  FIXTURES_REQUIRED "${replay_fixtures}" LABELS "schema;e2e" TIMEOUT 180
  ENVIRONMENT "${schema_env};PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${PROJECT_SOURCE_DIR}/tests/python;RIMUD_BINARY=$<TARGET_FILE:rimud>")
