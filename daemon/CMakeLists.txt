# rimud: the daemon composes the layers. The socket server and rimuctl come first (daemon-
# socket's folders); the pipeline, configuration, recorder, replay and main are daemon-core's.
rimud_add_subdirectory_if_present(server)
rimud_add_subdirectory_if_present(rimuctl)

# The pipeline needs the alignment and the health engine; until both are in the tree there
# is nothing of rimud to build (the server and rimuctl still build on their own).
if(NOT (TARGET rimu_alignment AND TARGET rimu_health AND TARGET rimu_transport AND TARGET rimu_candump))
  message(STATUS "rimud: alignment, health engine, transport or candump missing; rimud not built")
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
  config/config_render.cpp)
target_link_libraries(rimu_daemon_config
  PUBLIC rimu_health rimu_alignment rimu_transport_codec nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus rimud_warnings)
