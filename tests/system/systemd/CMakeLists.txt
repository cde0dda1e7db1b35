# system_systemd: rimud.service and rimud.socket under a real systemd (Debian 12 minbase
# with systemd as PID 1) in QEMU, installed by `cmake --install` of this build tree. See
# docs/system-test.md, "The systemd guest".

# The scenario the guest plays into vcan0, and its truth (made by rimu-sim at build time).
set(systemd_guest_data
  ${CMAKE_CURRENT_BINARY_DIR}/data/scenario.log
  ${CMAKE_CURRENT_BINARY_DIR}/data/scenario.truth.json)
add_custom_command(
  OUTPUT ${systemd_guest_data}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/data
  COMMAND rimu-sim ${CMAKE_CURRENT_SOURCE_DIR}/guest-scenario.toml -o ${CMAKE_CURRENT_BINARY_DIR}/data/scenario.log
          --truth ${CMAKE_CURRENT_BINARY_DIR}/data/scenario.truth.json
  DEPENDS rimu-sim ${CMAKE_CURRENT_SOURCE_DIR}/guest-scenario.toml
  COMMENT "systemd guest: making the scenario log")
add_custom_target(system_systemd_data ALL DEPENDS ${systemd_guest_data})

set(systemd_guest_files)
foreach(f IN LISTS systemd_guest_data)
  list(APPEND systemd_guest_files --file ${f})
endforeach()

# Under the sanitizers the guest would need a second Debian bootstrap (libasan and friends)
# and LeakSanitizer's ptrace is refused by the unit's SystemCallFilter=: this entry runs in
# the release flavour (and any other unsanitized build) only.
if(RIMUD_SANITIZE)
  message(STATUS "tests/system/systemd: system_systemd is not registered in a sanitizer build (release flavour only)")
  return()
endif()

# The package package.deb checks, made once (tests/package: package.build) where that is
# registered; any other build packages the tree itself.
set(systemd_guest_package)
if(NOT RIMUD_FUZZ)
  set(systemd_guest_package --deb-dir ${CMAKE_BINARY_DIR}/tests/package/deb)
endif()
add_test(NAME system_systemd
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd-test.sh
          --name system_systemd
          --work-dir ${CMAKE_CURRENT_BINARY_DIR}/system_systemd
          --build-dir ${CMAKE_BINARY_DIR}
          --guest-cache ${CMAKE_BINARY_DIR}/tests/system/guest-cache
          --rootfs-cache ${CMAKE_CURRENT_BINARY_DIR}/rootfs-cache
          --steps ${CMAKE_CURRENT_SOURCE_DIR}/steps
          --timeout 540 ${systemd_guest_package}
          ${systemd_guest_files})
# A cold run bootstraps Debian (about 2.5 min here) before it boots; the guest's seven steps
# then take 2-5 min under TCG (more on a loaded host). COST: its seconds in CI on a quiet
# 2-core machine, so that it starts first (a clean tree has no cost data; docs/performance.md,
# "CI time").
# RESOURCE_LOCK: system_power_cut's guest waits for this one (tests/system/daemon).
set_tests_properties(system_systemd PROPERTIES LABELS "system;systemd-guest" TIMEOUT 900 PROCESSORS 1
                     FIXTURES_REQUIRED rimud_package COST 167 RESOURCE_LOCK qemu_guest_systemd)
