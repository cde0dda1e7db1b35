# The scenario library (docs/sim.md, "Scenario library"): short scenarios with known answers,
# generated at test time by rimu-sim. Include this file from any CMakeLists.txt to loop over
# them, e.g. the daemon's replay regression:
#
#   include(${PROJECT_SOURCE_DIR}/tests/scenarios/scenarios.cmake)
#   foreach(name IN LISTS RIMU_SCENARIOS)
#     rimu_scenario_outputs(${name} log truth slcan)
#     add_test(NAME daemon.replay.${name} COMMAND rimud --replay ${log} ...)
#     set_tests_properties(daemon.replay.${name} PROPERTIES FIXTURES_REQUIRED rimu_scenario_${name})
#   endforeach()
#
# The CTest fixture rimu_scenario_<name> (added by tests/scenarios/CMakeLists.txt) runs rimu-sim
# and leaves the candump log, the truth JSON and the slcan stream (with timestamps) at the paths
# rimu_scenario_outputs() gives, before any test that requires it runs.
# Safe to include from several folders: it only sets variables and defines a function.

set(RIMU_SCENARIO_DIR ${CMAKE_CURRENT_LIST_DIR})
set(RIMU_SCENARIO_OUTPUT_DIR ${CMAKE_BINARY_DIR}/scenarios)
set(RIMU_SCENARIOS
  healthy_static
  healthy_dynamic
  healthy_trajectory
  healthy_bias_walk
  bias_single
  ramp_single
  stuck_static
  stuck_dynamic
  noise_increase
  intermittent_bias
  dropout_permanent
  dropout_temporary
  self_test_flag
  over_temperature_flag
  no_measurement
  saturation
  double_78_same_sign
  double_78_opposite_sign
  double_124_same_sign
  double_124_opposite_sign
  sequential_faults
  node_reboot
  junk_traffic
  bus_off_recovers
  clock_extremes_1khz)

# rimu_scenario_outputs(<name> <log_var> <truth_var> <slcan_var>): where the fixture writes.
function(rimu_scenario_outputs name log_var truth_var slcan_var)
  set(${log_var} ${RIMU_SCENARIO_OUTPUT_DIR}/${name}.log PARENT_SCOPE)
  set(${truth_var} ${RIMU_SCENARIO_OUTPUT_DIR}/${name}.truth.json PARENT_SCOPE)
  set(${slcan_var} ${RIMU_SCENARIO_OUTPUT_DIR}/${name}.slcan PARENT_SCOPE)
endfunction()
