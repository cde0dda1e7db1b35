# The manual pages (man/): each renders without a warning, each program's options and
# commands (its --help) are in its page, every configuration key rimud accepts is in
# rimud.toml(5). Labels: man.
# Text checked against --help: the same under the sanitizers, so release flavour only
# (docs/performance.md, "CI time").
if(RIMUD_SANITIZE)
  return()
endif()
set(sources ${PROJECT_SOURCE_DIR}/man)
foreach(page IN LISTS RIMUD_MAN_PAGES)
  add_test(NAME man.render.${page} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_man.sh ${RIMUD_MAN_DIR}/${page})
  set_tests_properties(man.render.${page} PROPERTIES LABELS man)
endforeach()

foreach(program rimud rimuctl rimu-sim rimu-mc rimu-align rimu-cal)
  set(section 1)
  if(program STREQUAL "rimud")
    set(section 8)
  endif()
  add_test(NAME man.options.${program}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_man_options.py $<TARGET_FILE:${program}>
            ${sources}/${program}.${section}.scd)
  set_tests_properties(man.options.${program} PROPERTIES LABELS man)
endforeach()

add_test(NAME man.config_keys
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_config_keys.py $<TARGET_FILE:rimud> ${sources}/rimud.toml.5.scd)
set_tests_properties(man.config_keys PROPERTIES LABELS man)
