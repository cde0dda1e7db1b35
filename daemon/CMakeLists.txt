# rimud composes fdi/, drivers/ and replay/ (daemon/README.md); it never includes tools/.
add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(service)

# The layers come from folders added before this one; without one rimud cannot be built, and
# the configure step says which.
foreach(layer rimu_fdi rimu_health rimu_alignment rimu_transport rimu_candump rimu_replay
              rimu_health_server rimu_service)
  if(NOT TARGET ${layer})
    message(FATAL_ERROR "daemon/: rimud needs the library ${layer}, which no folder added before daemon/ defines")
  endif()
endforeach()

find_package(tomlplusplus 3 REQUIRED)

# Strict TOML reading (unknown keys refused, types and ranges checked, complaints with key and
# line): the configuration reads through it, and so do the tools' own files (rimu-sim's
# scenarios). A tool may link it; it links nothing of the daemon.
add_library(rimu_strict_toml STATIC config/strict_toml.cpp)
target_include_directories(rimu_strict_toml PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_strict_toml PUBLIC tomlplusplus::tomlplusplus PRIVATE rimud_warnings)

find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Configuration: TOML in, the effective configuration out (as TOML and as the CONFIG object).
add_library(rimu_daemon_config STATIC
  config/config_error.cpp
  config/daemon_config.cpp
  config/config_reading.cpp
  config/settings_tables.cpp
  config/service_tables.cpp
  config/node_tables.cpp
  config/source_tables.cpp
  config/config_resolve.cpp
  config/layer_problem_keys.cpp
  config/config_loader.cpp
  config/config_render.cpp
  config/layer_checks.cpp
  config/unit_hints.cpp)
target_link_libraries(rimu_daemon_config
  PUBLIC rimu_health rimu_alignment rimu_transport_codec rimu_health_protocol nlohmann_json::nlohmann_json
  PRIVATE rimu_strict_toml rimud_warnings)
rimud_sanitizer_pch(rimu_daemon_config <Eigen/Core> <toml++/toml.h>)

# The pipeline and what it produces: sources -> router -> aligner -> health engine, the
# HEALTH/STATS objects, the recorder. No I/O of its own except the recorder's files.
add_library(rimu_daemon_pipeline STATIC
  pipeline/latency_histogram.cpp
  pipeline/pipeline.cpp
  pipeline/setup_check.cpp
  json/health_json.cpp
  json/setup_json.cpp
  recorder/rotating_file.cpp
  recorder/recorder_writer.cpp
  recorder/recorder.cpp)
target_link_libraries(rimu_daemon_pipeline
  PUBLIC rimu_daemon_config rimu_replay rimu_transport rimu_alignment rimu_health rimu_candump nlohmann_json::nlohmann_json
  PRIVATE rimud_warnings)

add_subdirectory(metrics)

# The application: command line, the live daemon, the replay run, the socket's provider.
add_library(rimu_daemon_app STATIC
  app/command_line.cpp
  app/health_service.cpp
  app/health_outputs.cpp
  app/replay_summary.cpp
  app/epoch_csv.cpp
  app/stderr_writer.cpp
  app/journal_nodes.cpp
  app/config_reload.cpp
  app/replay_run.cpp
  app/termination_signals.cpp
  app/live_daemon.cpp)
target_compile_definitions(rimu_daemon_app PRIVATE RIMUD_VERSION="${PROJECT_VERSION}")
target_link_libraries(rimu_daemon_app
  PUBLIC rimu_replay rimu_daemon_pipeline rimu_health_server rimu_service rimu_metrics
  PRIVATE CLI11::CLI11 rimud_warnings)

add_executable(rimud app/main.cpp)
target_link_libraries(rimud PRIVATE rimu_daemon_app rimud_warnings)
install(TARGETS rimud RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
