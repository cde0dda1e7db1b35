# Installs the units with ExecStart= pointing at the installed rimud.
include(GNUInstallDirs)
set(RIMUD_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "where systemd units are installed (relative to the prefix)")
set(RIMUD_SYSUSERS_DIR "lib/sysusers.d" CACHE STRING "where sysusers.d files are installed (relative to the prefix)")

foreach(unit rimud.service rimud.socket rimud-can@.service)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${unit} text)
  string(REPLACE "/usr/bin/rimud" "${CMAKE_INSTALL_FULL_BINDIR}/rimud" text "${text}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${unit} "${text}")
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${unit} DESTINATION ${RIMUD_SYSTEMD_UNIT_DIR})
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  rimud.service rimud.socket rimud-can@.service)
install(FILES rimud.sysusers DESTINATION ${RIMUD_SYSUSERS_DIR} RENAME rimud.conf)
install(FILES ${PROJECT_SOURCE_DIR}/docs/protocol.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
