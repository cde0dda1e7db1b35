# The CI guards of the headline claims (issue 15 item 3), label `stat`: the online targets of
# docs/fdi.md section 4 at reduced trial counts, judged by one-sided Clopper-Pearson bounds
# (online_targets.csv; rows today's detector does not meet carry `stat-pending` instead), and
# the healthy false-isolation rate. Release flavour only: under the sanitizers the Monte Carlo
# runs ten times slower and checks nothing the release run does not, so they are not
# registered there at all (RIMUD_SANITIZE).
# The bounds themselves are unit-tested in every flavour.
rimud_add_gtest(stat_test SOURCES binomial_bound_test.cpp binomial_bound.cpp LIBS Boost::headers)
target_include_directories(stat_test PRIVATE ${PROJECT_SOURCE_DIR})

if(RIMUD_SANITIZE)
  return()
endif()

add_executable(online_targets_check online_targets_check.cpp binomial_bound.cpp)
target_link_libraries(online_targets_check PRIVATE rimu_mc Boost::headers rimud_warnings)

file(STRINGS online_targets.csv target_rows REGEX "^[a-z]")
foreach(row IN LISTS target_rows)
  string(REPLACE "," ";" fields "${row}")
  list(GET fields 0 name)
  list(GET fields 1 label)
  list(GET fields 2 arguments)
  separate_arguments(arguments UNIX_COMMAND "${arguments}")
  add_test(NAME stat.online.${name} COMMAND online_targets_check ${arguments})
  set_tests_properties(stat.online.${name} PROPERTIES LABELS ${label} TIMEOUT 300)
endforeach()

# The reproduction against the paper's printed numbers (paper_numbers.csv, its known misfits in
# paper_deviations.csv).
add_executable(paper_numbers_check paper_numbers_check.cpp)
target_link_libraries(paper_numbers_check PRIVATE rimu_mc rimud_warnings)
add_test(NAME stat.paper
  COMMAND paper_numbers_check ${CMAKE_CURRENT_SOURCE_DIR}/paper_numbers.csv ${CMAKE_CURRENT_SOURCE_DIR}/paper_deviations.csv)
set_tests_properties(stat.paper PROPERTIES LABELS stat TIMEOUT 300)

# The generated documents against what their generators make now (issue 15 item 3).
# docs/reproduction.md: `rimu-mc report` over its template, about a second of CPU.
add_test(NAME stat.docs.reproduction
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generated_doc_check.sh ${PROJECT_SOURCE_DIR}/docs/reproduction.md
          "bash scripts/reproduce-paper.sh" -- $<TARGET_FILE:rimu-mc> report --template
          ${PROJECT_SOURCE_DIR}/tools/mc/reproduction.md.in --threads 1)
set_tests_properties(stat.docs.reproduction PROPERTIES LABELS stat TIMEOUT 300)
# docs/fdi.md section 4: its generated parts against the committed CSVs (scripts/doc_tables.py),
# and the CSV of the detector rows against tools/mc/detector-rows.sh run now (100,000 online
# trials, about half a minute of CPU).
add_test(NAME stat.docs.fdi COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/doc_tables.py --check)
add_test(NAME stat.docs.detector_rows
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generated_doc_check.sh ${PROJECT_SOURCE_DIR}/docs/figures/detector_rows.csv
          "bash tools/mc/detector-rows.sh > docs/figures/detector_rows.csv, then python3 scripts/doc_tables.py" --
          bash ${PROJECT_SOURCE_DIR}/tools/mc/detector-rows.sh --build-dir ${CMAKE_BINARY_DIR})
set_tests_properties(stat.docs.fdi stat.docs.detector_rows PROPERTIES LABELS stat TIMEOUT 600)

# No typed measurement in the reproduction template's prose: every number a placeholder, one
# of the paper's, or a constant listed with its reason (typed_numbers_allowed.csv).
add_test(NAME stat.docs.typed_numbers
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/typed_numbers_check.py ${PROJECT_SOURCE_DIR}/tools/mc/reproduction.md.in
          ${CMAKE_CURRENT_SOURCE_DIR}/paper_numbers.csv ${CMAKE_CURRENT_SOURCE_DIR}/typed_numbers_allowed.csv)
set_tests_properties(stat.docs.typed_numbers PROPERTIES LABELS stat)
