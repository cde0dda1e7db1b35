# QEMU system tests: a real Debian kernel (vcan, CAN_RAW, a 16550 UART) booted under TCG runs
# our binaries against real kernel interfaces. See docs/system-test.md.

add_executable(rimu-frame-capture frame_capture.cpp)
target_link_libraries(rimu-frame-capture PRIVATE rimu_transport rimu_candump rimud_warnings)

# The frames the driver steps put on vcan0 and ttyS1, and what they must decode to; made
# by a script that shares no code with the C++ codec.
set(system_drivers_data
  ${CMAKE_CURRENT_BINARY_DIR}/drivers-data/frames.log
  ${CMAKE_CURRENT_BINARY_DIR}/drivers-data/samples.log
  ${CMAKE_CURRENT_BINARY_DIR}/drivers-data/expected-samples.txt
  ${CMAKE_CURRENT_BINARY_DIR}/drivers-data/slcan-feed.txt
  ${CMAKE_CURRENT_BINARY_DIR}/drivers-data/slcan-expected.log)
add_custom_command(
  OUTPUT ${system_drivers_data}
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/drivers/make-frames.py
          ${CMAKE_CURRENT_BINARY_DIR}/drivers-data
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drivers/make-frames.py
  COMMENT "system test: making the driver steps' frames")
add_custom_target(system_drivers_data ALL DEPENDS ${system_drivers_data})
add_dependencies(rimu-frame-capture system_drivers_data)

set(system_drivers_files)
foreach(f IN LISTS system_drivers_data)
  list(APPEND system_drivers_files --file ${f})
endforeach()

# Downloaded .debs and the unpacked kernel; RIMUD_GUEST_CACHE (environment) may point
# several build trees at one cache.
set(system_guest_cache ${CMAKE_CURRENT_BINARY_DIR}/guest-cache)

add_test(NAME system_drivers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system-test.sh
          --name system_drivers
          --work-dir ${CMAKE_CURRENT_BINARY_DIR}/system_drivers
          --cache-dir ${system_guest_cache}
          --steps ${CMAKE_CURRENT_SOURCE_DIR}/drivers/steps
          --bin $<TARGET_FILE:rimu-frame-capture>
          ${system_drivers_files})
# COST: its seconds in CI on a quiet 2-core machine, so that it starts before the unit tests
# (a clean tree has no cost data; docs/performance.md, "CI time").
# RESOURCE_LOCK: system_power_cut's guest waits for this one (tests/system/daemon).
set_tests_properties(system_drivers PROPERTIES LABELS system TIMEOUT 600 PROCESSORS 1 COST 25
                     RESOURCE_LOCK qemu_guest_drivers)

# rimud itself in the guest (uses system_guest_cache), and under systemd.
add_subdirectory(daemon)
add_subdirectory(systemd)

# The guest's step helpers, on the host under the same busybox sh: fast, no QEMU.
find_program(RIMUD_BUSYBOX busybox)
if(RIMUD_BUSYBOX)
  set(system_busybox ${RIMUD_BUSYBOX})
else()
  # Not silently skipped: without busybox the test runs and fails, naming what is missing.
  set(system_busybox busybox-not-installed-run-scripts-install-deps.sh)
endif()
add_test(NAME system_step_lib
  COMMAND ${system_busybox} sh ${CMAKE_CURRENT_SOURCE_DIR}/step-lib-test.sh
          ${CMAKE_CURRENT_SOURCE_DIR}/guest/step-lib.sh)
set_tests_properties(system_step_lib PROPERTIES LABELS unit)
