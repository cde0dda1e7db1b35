# rimu-align: a candump log through the decoder and the EpochAligner, printing the epoch stream.
add_library(rimu_align STATIC epoch_line.cpp log_alignment.cpp)
target_include_directories(rimu_align PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_align PUBLIC rimu_alignment rimu_transport_codec rimu_candump
                      PRIVATE rimud_warnings)

add_executable(rimu-align main.cpp)
target_link_libraries(rimu-align PRIVATE rimu_align rimud_warnings)
install(TARGETS rimu-align RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
