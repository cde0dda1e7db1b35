# The system integration around rimud (units, sysusers entry, the example
# /etc/rimud/rimud.toml, documentation); each program installs from its own folder (rimud
# from daemon/, rimuctl from tools/rimuctl/).
#
#   cmake --install BUILD [--prefix /usr]      (DESTDIR=... for a staging tree)
#
# Paths inside the units follow the prefix given at install time, so that `--prefix` and
# DESTDIR give units that start the binary and read the configuration they were installed
# with: /usr -> /usr/bin/rimud and /etc/rimud/rimud.toml (the units as written here),
# /usr/local -> /usr/local/bin/rimud and /usr/local/etc/rimud/rimud.toml.
set(RIMUD_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "where systemd units are installed (relative to the prefix)")
set(RIMUD_SYSUSERS_DIR "lib/sysusers.d" CACHE STRING "where sysusers.d files are installed (relative to the prefix)")

install(CODE "
  set(RIMUD_UNIT_SOURCES \"${CMAKE_CURRENT_SOURCE_DIR}/rimud.service;${CMAKE_CURRENT_SOURCE_DIR}/rimud.socket;${CMAKE_CURRENT_SOURCE_DIR}/rimud-can@.service\")
  set(RIMUD_EXAMPLE_CONFIG \"${CMAKE_CURRENT_SOURCE_DIR}/rimud.toml\")
  set(RIMUD_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(RIMUD_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
  set(RIMUD_DOCDIR \"${CMAKE_INSTALL_DOCDIR}\")
  set(RIMUD_UNIT_DIR \"${RIMUD_SYSTEMD_UNIT_DIR}\")
  set(RIMUD_UNIT_WORK_DIR \"${CMAKE_CURRENT_BINARY_DIR}/units-for-install\")")
install(SCRIPT install-units.cmake)
install(FILES rimud.sysusers DESTINATION ${RIMUD_SYSUSERS_DIR} RENAME rimud.conf)
set(RIMUD_CATALOG_DIR "lib/systemd/catalog" CACHE STRING "where journal catalog files are installed (relative to the prefix)")
install(FILES rimud.catalog DESTINATION ${RIMUD_CATALOG_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/protocol.md ${PROJECT_SOURCE_DIR}/docs/configuration.md
              ${PROJECT_SOURCE_DIR}/docs/daemon.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
