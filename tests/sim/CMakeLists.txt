include(${PROJECT_SOURCE_DIR}/tests/scenarios/scenarios.cmake)
string(REPLACE ";" "," rimu_scenario_names_csv "${RIMU_SCENARIOS}")

# python3-can is a Debian package: Debian's interpreter, not whatever python3 is first on PATH.
# Without it the test fails (naming the path), it is not skipped.
find_program(RIMU_SIM_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT RIMU_SIM_DEBIAN_PYTHON)
  set(RIMU_SIM_DEBIAN_PYTHON "/missing/usr/bin/python3")
endif()

# The scenario files, the models, the expected health, the simulation; the command line and
# the scenario library through the rimu-sim executable; its logs read back by python-can.
rimud_add_gtest(sim_test
  SOURCES scenario_file_test.cpp sim_model_test.cpp expected_health_test.cpp simulation_test.cpp
          command_line_test.cpp scenario_library_test.cpp python_can_test.cpp
          trajectory_shaping_test.cpp
  LIBS rimu_sim
  LABELS sim)
add_dependencies(sim_test rimu-sim)
target_compile_definitions(sim_test PRIVATE
  RIMU_SIM_EXE="$<TARGET_FILE:rimu-sim>"
  RIMU_SCENARIO_DIR="${RIMU_SCENARIO_DIR}"
  RIMU_SCENARIO_NAMES="${rimu_scenario_names_csv}"
  RIMU_REAL_DATA_DIR="${RIMU_REAL_DATA_DIR}"
  RIMU_DEBIAN_PYTHON="${RIMU_SIM_DEBIAN_PYTHON}"
  RIMU_PRINT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/print_candump_python_can.py")

# `rimu-sim --check` on broken scenarios: every message word for word, with its line and exit
# status (tests/check_messages.py; --record rewrites the file from the binary).
add_test(NAME sim.scenario_messages
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/check_messages.py
          ${CMAKE_CURRENT_SOURCE_DIR}/scenario_messages.txt $<TARGET_FILE:rimu-sim> --check {})
# Empty: the real-data folder unset, whatever the caller's environment says.
set_tests_properties(sim.scenario_messages PROPERTIES LABELS sim TIMEOUT 120 ENVIRONMENT "RIMU_REAL_DATA_DIR=")
