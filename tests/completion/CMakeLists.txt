# The bash completion of each program (completion/), in a real bash with bash-completion
# loaded, against the program's own --help. Labels: completion.
# Text checked against --help: the same under the sanitizers, so release flavour only
# (docs/performance.md, "CI time").
if(RIMUD_SANITIZE)
  return()
endif()
foreach(program rimud rimuctl rimu-sim rimu-mc rimu-align rimu-cal)
  add_test(NAME completion.${program}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_completion.py $<TARGET_FILE:${program}>
            ${PROJECT_SOURCE_DIR}/completion/${program})
  set_tests_properties(completion.${program} PROPERTIES LABELS completion)
endforeach()
