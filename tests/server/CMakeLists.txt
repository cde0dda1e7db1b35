add_library(rimu_server_test_support STATIC server_test_support.cpp)
target_link_libraries(rimu_server_test_support PUBLIC rimu_health_server PRIVATE rimud_warnings)

# The request grammar, the line assembler and the client admission limits (pure); docs/protocol.md against
# daemon/protocol/health_protocol.hpp; the server over real Unix and TCP sockets with a
# scripted HealthProvider (protocol, limits, socket file, reset authorisation, socket
# activation); systemd notification and privilege drop.
rimud_add_gtest(server_test
  SOURCES request_line_test.cpp request_line_assembler_test.cpp protocol_document_test.cpp client_admission_test.cpp
          health_server_protocol_test.cpp health_server_limits_test.cpp socket_file_test.cpp
          reset_authorisation_test.cpp socket_activation_test.cpp service_notifier_test.cpp privilege_drop_test.cpp
  LIBS rimu_server_test_support rimu_health_server rimu_health_protocol rimu_service
  LABELS server)
target_compile_definitions(server_test PRIVATE RIMU_PROTOCOL_DOC="${PROJECT_SOURCE_DIR}/docs/protocol.md")
