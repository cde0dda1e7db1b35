add_library(rimu_server_test_support STATIC server_test_support.cpp)
target_link_libraries(rimu_server_test_support PUBLIC rimu_health_server PRIVATE rimud_warnings)

# Pure: the request grammar and the line assembler.
rimud_add_gtest(server_request_line_test
  SOURCES request_line_test.cpp request_line_assembler_test.cpp
  LIBS rimu_health_server
  LABELS server)

# docs/protocol.md names what daemon/protocol/health_protocol.hpp defines.
rimud_add_gtest(server_protocol_document_test
  SOURCES protocol_document_test.cpp
  LIBS rimu_health_protocol
  LABELS server)
target_compile_definitions(server_protocol_document_test PRIVATE
  RIMU_PROTOCOL_DOC="${PROJECT_SOURCE_DIR}/docs/protocol.md")


# The server over real Unix and TCP sockets, with a scripted HealthProvider.
rimud_add_gtest(server_protocol_test
  SOURCES health_server_protocol_test.cpp
  LIBS rimu_server_test_support
  LABELS server)
rimud_add_gtest(server_limits_test
  SOURCES health_server_limits_test.cpp
  LIBS rimu_server_test_support
  LABELS server)
rimud_add_gtest(server_socket_file_test
  SOURCES socket_file_test.cpp
  LIBS rimu_server_test_support
  LABELS server)
rimud_add_gtest(server_reset_authorisation_test
  SOURCES reset_authorisation_test.cpp
  LIBS rimu_server_test_support
  LABELS server)
rimud_add_gtest(server_socket_activation_test
  SOURCES socket_activation_test.cpp
  LIBS rimu_server_test_support
  LABELS server)

# systemd notification and privilege drop.
rimud_add_gtest(server_service_notifier_test
  SOURCES service_notifier_test.cpp
  LIBS rimu_service
  LABELS server)
rimud_add_gtest(server_privilege_drop_test
  SOURCES privilege_drop_test.cpp
  LIBS rimu_service rimu_server_test_support
  LABELS server)
