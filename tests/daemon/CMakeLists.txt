# rimud: configuration, JSON, recorder, pipeline, and end to end through the real binary.
if(NOT TARGET rimud)
  return()
endif()

find_package(nlohmann_json 3 REQUIRED)

add_library(rimu_daemon_test_support STATIC rimud_process.cpp)
target_link_libraries(rimu_daemon_test_support PUBLIC nlohmann_json::nlohmann_json GTest::gtest PRIVATE rimud_warnings)

rimud_add_gtest(daemon_config_test
  SOURCES config_test.cpp
  LIBS rimu_daemon_config)

# End to end through `rimud --replay`: one check per scenario of rimu-sim's library, each
# requiring the fixture that generates its log and truth (tests/scenarios/).
if(TARGET rimu-sim AND EXISTS ${PROJECT_SOURCE_DIR}/tests/scenarios/scenarios.cmake)
  include(${PROJECT_SOURCE_DIR}/tests/scenarios/scenarios.cmake)
  add_executable(daemon_scenario_replay_check scenario_replay_check.cpp)
  target_link_libraries(daemon_scenario_replay_check PRIVATE rimu_daemon_test_support rimu_daemon_pipeline
                        GTest::gtest rimud_warnings)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/scenario_configs)
  file(MAKE_DIRECTORY ${work})
  foreach(name IN LISTS RIMU_SCENARIOS)
    rimu_scenario_outputs(${name} log truth slcan)
    add_test(NAME daemon.replay.${name}
      COMMAND daemon_scenario_replay_check $<TARGET_FILE:rimud> ${log} ${truth} ${work})
    set_tests_properties(daemon.replay.${name} PROPERTIES
      FIXTURES_REQUIRED rimu_scenario_${name} LABELS "daemon;e2e" TIMEOUT 120)
  endforeach()
endif()
