add_library(rimu_server_test_support STATIC server_test_support.cpp)
target_link_libraries(rimu_server_test_support PUBLIC rimu_health_server PRIVATE rimud_warnings)

# Pure: the request grammar and the line assembler.
rimud_add_gtest(server_request_line_test
  SOURCES request_line_test.cpp request_line_assembler_test.cpp
  LIBS rimu_health_server
  LABELS unit server)


# The server over real Unix and TCP sockets, with a scripted HealthProvider.
rimud_add_gtest(server_protocol_test
  SOURCES health_server_protocol_test.cpp
  LIBS rimu_server_test_support
  LABELS unit server)
rimud_add_gtest(server_limits_test
  SOURCES health_server_limits_test.cpp
  LIBS rimu_server_test_support
  LABELS unit server)
