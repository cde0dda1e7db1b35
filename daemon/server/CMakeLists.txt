find_package(nlohmann_json 3.11 REQUIRED)
pkg_check_modules(RIMU_SERVER_SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# The health socket server (docs/protocol.md) and its pure parts.
add_library(rimu_health_server STATIC
  request_line.cpp
  peer_authoriser.cpp
  client_admission.cpp
  unix_socket_file.cpp
  activation_sockets.cpp
  client_session.cpp
  health_server.cpp)
target_include_directories(rimu_health_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_health_server
  PUBLIC rimu_health_protocol Boost::headers nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::RIMU_SERVER_SYSTEMD rimud_warnings)
