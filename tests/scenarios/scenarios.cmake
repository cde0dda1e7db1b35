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

# Real flights (tests/scenarios/flights/, docs/sim.md "Real flights"): rimu-sim driven by the
# EuRoC accelerometer logs in ${RIMU_REAL_DATA_DIR}/imu (shared/, outside the repository: the
# generation fails, naming the folder, when it is missing). Their own folder and list: each is
# 45-135 s of flight, so the in-process library comparison (sim_test) leaves them out.
set(RIMU_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/real-data" CACHE PATH
    "the real-data folder of shared/ (candump/ logs the replay tests read, imu/ flights the scenarios fly)")
set(RIMU_FLIGHT_SCENARIO_DIR ${CMAKE_CURRENT_LIST_DIR}/flights)
set(RIMU_FLIGHT_SCENARIOS
  flight_mh03_100hz_10hz
  flight_v103_100hz_10hz
  flight_mh03_100hz_25hz
  flight_v103_100hz_25hz
  flight_mh03_200hz_40hz
  flight_v103_200hz_40hz
  flight_mh03_1000hz_80hz
  flight_v103_1000hz_80hz
  flight_mh03_100hz_10hz_bias_5sigma
  flight_mh03_100hz_10hz_bias_8sigma
  flight_mh03_100hz_10hz_double_124_same_sign
  flight_mh03_100hz_10hz_double_124_opposite_sign
  flight_mh03_100hz_10hz_double_78_same_sign
  flight_mh03_100hz_10hz_double_78_opposite_sign
  flight_mh03_100hz_10hz_stuck
  flight_mh03_100hz_10hz_ramp
  flight_mh03_100hz_10hz_noise
  flight_mh03_100hz_10hz_landing_bias
  flight_mh03_200hz_40hz_bias_5sigma
  flight_mh03_200hz_40hz_bias_8sigma
  flight_mh03_200hz_40hz_double_124_same_sign
  flight_mh03_200hz_40hz_double_124_opposite_sign
  flight_mh03_200hz_40hz_double_78_same_sign
  flight_mh03_200hz_40hz_double_78_opposite_sign
  flight_mh03_200hz_40hz_stuck
  flight_mh03_200hz_40hz_ramp
  flight_mh03_200hz_40hz_noise
  flight_mh03_200hz_40hz_landing_bias)
# Flights whose expected end state is the truth but that rimud does not reach yet. At 13d6633
# all but five latched healthy nodes (issue 14's table). With issue 14 item 3's persistence
# rules (docs/fdi.md section 7: dynamic evidence needs 16 epochs and 0.4 s of confirmation) no
# healthy flight latches and the six left before pass (healthy 100/25 and 1000/80 of both
# flights, V1_03 at 100/10, the landing bias); their price is here: a noise increase in flight
# is isolated late at 100 Hz (2.65 s from its onset since weak evidence in flight waits 1 s)
# and not at all at 200 Hz, and the 200 Hz ramp 1.2 s after its target (the confirmation). Their CTests carry the label pending-detector, which
# scripts/test.sh leaves out; the list is to shrink to nothing (docs/sim.md, "Real flights";
# docs/fdi.md section 8).
set(RIMU_FLIGHT_SCENARIOS_PENDING_DETECTOR
  flight_mh03_100hz_10hz_noise
  flight_mh03_200hz_40hz_noise
  flight_mh03_200hz_40hz_ramp)

# rimu_scenario_outputs(<name> <log_var> <truth_var> <slcan_var>): where the fixture writes.
function(rimu_scenario_outputs name log_var truth_var slcan_var)
  set(${log_var} ${RIMU_SCENARIO_OUTPUT_DIR}/${name}.log PARENT_SCOPE)
  set(${truth_var} ${RIMU_SCENARIO_OUTPUT_DIR}/${name}.truth.json PARENT_SCOPE)
  set(${slcan_var} ${RIMU_SCENARIO_OUTPUT_DIR}/${name}.slcan PARENT_SCOPE)
endfunction()
