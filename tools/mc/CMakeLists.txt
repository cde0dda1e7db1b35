# The experiments as a library, so tests and benchmarks call the very code rimu-mc runs.
add_library(rimu_mc
  trial_model.cpp
  outcome_tally.cpp
  monte_carlo.cpp
  experiments.cpp
  report_format.cpp
  argument_parsing.cpp
  reproduction_report.cpp
  online_experiment.cpp
  command_line.cpp)
target_include_directories(rimu_mc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_mc PUBLIC rimu_fdi rimu_health rimu_random Threads::Threads PRIVATE rimud_warnings)

add_executable(rimu-mc main.cpp)
target_link_libraries(rimu-mc PRIVATE rimu_mc rimud_warnings)
install(TARGETS rimu-mc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
