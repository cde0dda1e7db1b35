# Run by `cmake --install` (systemd/CMakeLists.txt sets the RIMUD_* variables just before).
# Here CMAKE_INSTALL_PREFIX is the prefix of this installation (--prefix), which is why the
# units are written now and not when the build is configured.
#
# Writes the units with this installation's paths for rimud, its configuration and its
# documentation, and installs the example configuration, never over an existing one.

function(rimud_full_dir out relative_or_absolute)
  if(IS_ABSOLUTE "${relative_or_absolute}")
    set(${out} "${relative_or_absolute}" PARENT_SCOPE)
  else()
    set(${out} "${CMAKE_INSTALL_PREFIX}/${relative_or_absolute}" PARENT_SCOPE)
  endif()
endfunction()

rimud_full_dir(bindir "${RIMUD_BINDIR}")
rimud_full_dir(docdir "${RIMUD_DOCDIR}")
rimud_full_dir(unitdir "${RIMUD_UNIT_DIR}")
# GNUInstallDirs' rule for the configuration directory: /etc for the system prefixes, under
# /etc/opt for /opt/..., else under the prefix.
if(IS_ABSOLUTE "${RIMUD_SYSCONFDIR}")
  set(sysconfdir "${RIMUD_SYSCONFDIR}")
elseif(CMAKE_INSTALL_PREFIX MATCHES "^/(usr/?)?$")
  set(sysconfdir "/${RIMUD_SYSCONFDIR}")
elseif(CMAKE_INSTALL_PREFIX MATCHES "^/opt/")
  set(sysconfdir "/${RIMUD_SYSCONFDIR}${CMAKE_INSTALL_PREFIX}")
else()
  set(sysconfdir "${CMAKE_INSTALL_PREFIX}/${RIMUD_SYSCONFDIR}")
endif()

# In the build tree (an install script's CMAKE_CURRENT_BINARY_DIR is wherever cmake --install
# was started).
set(generated "${RIMUD_UNIT_WORK_DIR}")
file(MAKE_DIRECTORY "${generated}")
foreach(unit IN LISTS RIMUD_UNIT_SOURCES)
  file(READ "${unit}" text)
  # The units are written for prefix /usr; each path is replaced whole.
  string(REPLACE "/usr/bin/rimud" "${bindir}/rimud" text "${text}")
  string(REPLACE "/etc/rimud/" "${sysconfdir}/rimud/" text "${text}")
  string(REPLACE "/usr/share/doc/rimud/" "${docdir}/" text "${text}")
  get_filename_component(name "${unit}" NAME)
  file(WRITE "${generated}/${name}" "${text}")
  file(INSTALL DESTINATION "${unitdir}" TYPE FILE FILES "${generated}/${name}")
endforeach()

# An administrator's configuration is never replaced: the new example goes next to it.
set(config "$ENV{DESTDIR}${sysconfdir}/rimud/rimud.toml")
if(EXISTS "${config}")
  file(READ "${config}" installed)
  file(READ "${RIMUD_EXAMPLE_CONFIG}" example)
  if(NOT installed STREQUAL example)
    message(STATUS "Keeping: ${config} (differs from the example; the example is rimud.toml.example)")
    file(INSTALL DESTINATION "${sysconfdir}/rimud" TYPE FILE FILES "${RIMUD_EXAMPLE_CONFIG}"
         RENAME rimud.toml.example)
    return()
  endif()
endif()
file(INSTALL DESTINATION "${sysconfdir}/rimud" TYPE FILE FILES "${RIMUD_EXAMPLE_CONFIG}")
