# One CTest per scenario that generates its log, truth and slcan stream with rimu-sim; each is
# also the fixture rimu_scenario_<name> other tests (the daemon's replay) can require.
include(${CMAKE_CURRENT_SOURCE_DIR}/scenarios.cmake)
file(MAKE_DIRECTORY ${RIMU_SCENARIO_OUTPUT_DIR})
foreach(name IN LISTS RIMU_SCENARIOS)
  rimu_scenario_outputs(${name} log truth slcan)
  add_test(NAME sim.generate.${name}
    COMMAND rimu-sim ${RIMU_SCENARIO_DIR}/${name}.toml -o ${log} --truth ${truth} --slcan ${slcan} --slcan-timestamps)
  set_tests_properties(sim.generate.${name} PROPERTIES FIXTURES_SETUP rimu_scenario_${name} LABELS sim)
endforeach()

# The real flights: generated from shared/real-data, then replayed through rimud and checked
# against their truth like the library's (tests/daemon/scenario_replay_check.cpp).
# Release flavour only: under the sanitizers they replay 45-135 s of flight each at ASan's
# pace and reach no code the rest do not. rimud replays them with the configuration every
# scenario above gets (node count, rate, CAN base), and those, replayed under ASan + UBSan,
# cover the rates (100, 200, 1,000 Hz) and the faults (bias, double, stuck, ramp, dropout);
# rimu-sim's real-flight input (axes, loops, output filter, cubic) is sim_test's RealFlight
# suite, sanitized too (docs/performance.md, "CI time").
if(RIMUD_SANITIZE)
  return()
endif()
set(flight_configs ${CMAKE_CURRENT_BINARY_DIR}/flight_configs)
file(MAKE_DIRECTORY ${flight_configs})
foreach(name IN LISTS RIMU_FLIGHT_SCENARIOS)
  rimu_scenario_outputs(${name} log truth slcan)
  set(labels sim flight)
  set(replay_labels daemon e2e flight)
  if(name IN_LIST RIMU_FLIGHT_SCENARIOS_PENDING_DETECTOR)
    list(APPEND labels pending-detector)
    list(APPEND replay_labels pending-detector)
  endif()
  add_test(NAME sim.generate.${name} COMMAND rimu-sim ${RIMU_FLIGHT_SCENARIO_DIR}/${name}.toml -o ${log} --truth ${truth})
  set_tests_properties(sim.generate.${name} PROPERTIES FIXTURES_SETUP rimu_scenario_${name} LABELS "${labels}"
                       ENVIRONMENT "RIMU_REAL_DATA_DIR=${RIMU_REAL_DATA_DIR}")
  add_test(NAME daemon.replay.${name}
    COMMAND daemon_scenario_replay_check $<TARGET_FILE:rimud> ${log} ${truth} ${flight_configs})
  set_tests_properties(daemon.replay.${name} PROPERTIES
    FIXTURES_REQUIRED rimu_scenario_${name} LABELS "${replay_labels}" TIMEOUT 120)
endforeach()

# Issue 14's goal as a test: a few flight-minutes of each healthy flight at each rate and
# bandwidth (scripts/flight-figures.sh --check-minutes), failing on any false isolation.
add_test(NAME flight.stat.healthy_no_false_isolation
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/flight-figures.sh --check-minutes 3)
set_tests_properties(flight.stat.healthy_no_false_isolation PROPERTIES
  LABELS "stat;flight;pending-detector" TIMEOUT 900
  ENVIRONMENT "BUILD=${CMAKE_BINARY_DIR};RIMU_REAL_DATA_DIR=${RIMU_REAL_DATA_DIR}")

# What latches on a flight, isolation by isolation (scripts/flight-figures.sh --only latches).
add_executable(rimu-flight-latches flight_latches.cpp)
target_link_libraries(rimu-flight-latches PRIVATE rimu_daemon_pipeline rimu_sim rimud_warnings)
