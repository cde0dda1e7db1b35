# The CI scripts' own pieces (scripts/), checked against the real programs they read. Labels:
# scripts. Release flavour only: no code of ours runs, so the sanitizers change nothing.
if(RIMUD_SANITIZE OR RIMUD_FUZZ)
  return()
endif()
add_test(NAME scripts.ctest_summary
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ctest_summary_test.sh ${PROJECT_SOURCE_DIR}/scripts/ctest-summary.sh
          ${CMAKE_CURRENT_BINARY_DIR}/ctest_summary)
set_tests_properties(scripts.ctest_summary PROPERTIES LABELS scripts TIMEOUT 60)
add_test(NAME scripts.ctest_seed_costs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ctest_seed_costs_test.sh ${PROJECT_SOURCE_DIR}/scripts/ctest-seed-costs.py
          ${CMAKE_CURRENT_BINARY_DIR}/ctest_seed_costs)
set_tests_properties(scripts.ctest_seed_costs PROPERTIES LABELS scripts TIMEOUT 60)
add_test(NAME scripts.check_format
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format_test.sh ${PROJECT_SOURCE_DIR}/scripts/check-format.sh
          ${PROJECT_SOURCE_DIR}/.clang-format ${CMAKE_CURRENT_BINARY_DIR}/check_format)
set_tests_properties(scripts.check_format PROPERTIES LABELS scripts TIMEOUT 300)
