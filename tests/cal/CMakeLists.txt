# rimu-cal: the Allan deviation and its slope fit on drawn series (white-box), and the
# rimu-cal executable on rimu-sim logs of known noise and on bad input (black-box). Labels: cal.
rimud_add_gtest(cal_test
  SOURCES allan_deviation_test.cpp rimu_cal_test.cpp
  LIBS rimu_cal
  LABELS cal)
add_dependencies(cal_test rimu-cal rimu-sim)
target_compile_definitions(cal_test PRIVATE
  RIMU_CAL_EXE="$<TARGET_FILE:rimu-cal>"
  RIMU_SIM_EXE="$<TARGET_FILE:rimu-sim>"
  RIMU_CAL_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
