# The real tools. They are in scripts/install-deps.sh; without them the test fails (with the
# tool's path in the message) rather than being skipped.
find_program(RIMU_LOG2ASC log2asc)
find_program(RIMU_ASC2LOG asc2log)
# python3-can is a Debian package: Debian's interpreter, not whatever python3 is first on PATH.
find_program(RIMU_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
foreach(tool RIMU_LOG2ASC RIMU_ASC2LOG RIMU_DEBIAN_PYTHON)
  if(NOT ${tool})
    set(${tool} "/missing/${tool}")
  endif()
endforeach()
# The line codec and the reader, and both against the real tools.
rimud_add_gtest(candump_test
  SOURCES candump_line_test.cpp candump_reader_test.cpp candump_tools_test.cpp log_format_guess_test.cpp
  LIBS rimu_candump)
target_compile_definitions(candump_test PRIVATE
  RIMU_LOG2ASC="${RIMU_LOG2ASC}" RIMU_ASC2LOG="${RIMU_ASC2LOG}" RIMU_DEBIAN_PYTHON="${RIMU_DEBIAN_PYTHON}")
