# rimu-sim: the scenario simulator (docs/sim.md). The library is what the executable, the
# tests and the benchmark all run.
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_library(rimu_sim STATIC
  scenario.cpp
  toml_section.cpp
  scenario_file.cpp
  trajectory_csv.cpp
  trajectory_shaping.cpp
  motion_model.cpp
  node_parameters.cpp
  node_timebase.cpp
  node_faults.cpp
  sensor_channel.cpp
  bus_delivery.cpp
  bus_traffic.cpp
  expected_health.cpp
  node_stream.cpp
  simulation.cpp
  truth_file.cpp
  output_file.cpp
  recorder.cpp
  command_line.cpp)
target_include_directories(rimu_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_sim
  PUBLIC rimu_strict_toml rimu_transport_codec rimu_candump rimu_fdi rimu_random tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE CLI11::CLI11 rimud_warnings)

add_executable(rimu-sim main.cpp)
target_link_libraries(rimu-sim PRIVATE rimu_sim rimud_warnings)
install(TARGETS rimu-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
