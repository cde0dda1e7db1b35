# candump log format (can-utils 2020.11): line codec, streaming reader, writer. Pure.
add_library(rimu_candump STATIC
  candump_line.cpp
  candump_reader.cpp
  log_format_guess.cpp
  candump_writer.cpp)
target_link_libraries(rimu_candump PUBLIC rimu_driver_types PRIVATE rimud_warnings)
