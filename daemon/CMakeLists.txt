# rimud: the daemon composes the layers. The socket server and rimuctl come first (daemon-
# socket's folders); the pipeline, configuration, recorder, replay and main are daemon-core's.
rimud_add_subdirectory_if_present(server)
rimud_add_subdirectory_if_present(service)

# The pipeline needs the alignment and the health engine; until both are in the tree there
# is nothing of rimud to build (the server and rimuctl still build on their own).
if(NOT (TARGET rimu_alignment AND TARGET rimu_health AND TARGET rimu_transport AND TARGET rimu_candump
        AND TARGET rimu_health_server AND TARGET rimu_service))
  message(STATUS "rimud: a layer it composes is missing; rimud not built")
  return()
endif()

find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Configuration: TOML in, the effective configuration out (as TOML and as the CONFIG object).
add_library(rimu_daemon_config STATIC
  config/config_error.cpp
  config/daemon_config.cpp
  config/config_loader.cpp
  config/config_render.cpp
  config/layer_checks.cpp)
target_link_libraries(rimu_daemon_config
  PUBLIC rimu_health rimu_alignment rimu_transport_codec nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus rimud_warnings)

# The pipeline and what it produces: sources -> router -> aligner -> health engine, the
# HEALTH/STATS objects, the recorder. No I/O of its own except the recorder's files.
add_library(rimu_daemon_pipeline STATIC
  pipeline/latency_histogram.cpp
  pipeline/pipeline.cpp
  json/health_json.cpp
  recorder/rotating_file.cpp
  recorder/recorder.cpp)
target_link_libraries(rimu_daemon_pipeline
  PUBLIC rimu_daemon_config rimu_replay rimu_transport rimu_alignment rimu_health rimu_candump nlohmann_json::nlohmann_json
  PRIVATE rimud_warnings)

# The application: command line, the live daemon, the replay run, the socket's provider.
add_library(rimu_daemon_app STATIC
  app/command_line.cpp
  app/health_service.cpp
  app/health_outputs.cpp
  app/replay_run.cpp
  app/live_daemon.cpp)
target_compile_definitions(rimu_daemon_app PRIVATE RIMUD_VERSION="${PROJECT_VERSION}")
target_link_libraries(rimu_daemon_app
  PUBLIC rimu_replay rimu_daemon_pipeline rimu_health_server rimu_service
  PRIVATE CLI11::CLI11 rimud_warnings)

add_executable(rimud app/main.cpp)
target_link_libraries(rimud PRIVATE rimu_daemon_app rimud_warnings)
