# The manual pages, written in scdoc (man/*.scd) and rendered to roff at build time (target
# `man`, part of the default build), installed to share/man/manN.
#
# Without scdoc the pages are not built, with a message, unless the tests are configured
# (RIMUD_BUILD_TESTS): then the pages are part of what is tested, and a missing scdoc is an
# error, never a silent skip.
find_program(RIMUD_SCDOC scdoc)
if(NOT RIMUD_SCDOC)
  if(RIMUD_BUILD_TESTS)
    message(FATAL_ERROR "man/: scdoc not found; the tests render and check the manual pages "
                        "(install it: scripts/install-deps.sh, or configure with -DRIMUD_BUILD_TESTS=OFF)")
  endif()
  message(STATUS "man/: scdoc not found, the manual pages are not built or installed")
  return()
endif()

set(RIMUD_MAN_PAGES rimud.8 rimuctl.1 rimu-sim.1 rimu-mc.1 rimu-align.1 rimu-cal.1 rimud.toml.5)
set(rendered)
foreach(page IN LISTS RIMUD_MAN_PAGES)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${page}.scd)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${page})
  add_custom_command(
    OUTPUT ${output}
    COMMAND sh -c "\"$0\" < \"$1\" > \"$2.tmp\" && mv \"$2.tmp\" \"$2\"" ${RIMUD_SCDOC} ${source} ${output}
    DEPENDS ${source}
    COMMENT "scdoc: man/${page}"
    VERBATIM)
  list(APPEND rendered ${output})
  string(REGEX REPLACE "^.*\\.([0-9])$" "\\1" section ${page})
  install(FILES ${output} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
endforeach()
add_custom_target(man ALL DEPENDS ${rendered})
# For the tests (tests/man/): where the pages and their sources are.
set(RIMUD_MAN_PAGES ${RIMUD_MAN_PAGES} PARENT_SCOPE)
set(RIMUD_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
