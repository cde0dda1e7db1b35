# rimu-cal: a static recording's noise from the overlapping Allan deviation (docs/calibration.md).
find_package(CLI11 REQUIRED)

add_library(rimu_cal STATIC allan_deviation.cpp static_record.cpp calibration_report.cpp)
target_include_directories(rimu_cal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_cal PUBLIC rimu_transport_codec rimu_candump PRIVATE rimud_warnings)

add_executable(rimu-cal main.cpp)
target_link_libraries(rimu-cal PRIVATE rimu_cal CLI11::CLI11 rimud_warnings)
install(TARGETS rimu-cal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
