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
