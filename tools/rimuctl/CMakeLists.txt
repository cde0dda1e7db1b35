find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

# The client half and the renderings, apart from main, so the tests can use them directly.
add_library(rimu_rimuctl STATIC health_connection.cpp health_report.cpp flight_report.cpp)
target_include_directories(rimu_rimuctl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_rimuctl PUBLIC rimu_health_protocol Boost::headers nlohmann_json::nlohmann_json Threads::Threads PRIVATE rimud_warnings)

add_executable(rimuctl main.cpp)
target_link_libraries(rimuctl PRIVATE rimu_rimuctl CLI11::CLI11 rimud_warnings)
install(TARGETS rimuctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
