# system_daemon: the real rimud in the QEMU guest against the kernel's vcan0 and a 16550
# ttyS1, fed by can-utils and the host (docs/system-test.md); and
# system_daemon_replay_agreement: the same logs through `rimud --replay` on the host must
# end in the health the guest's live runs ended in.
find_package(nlohmann_json 3 REQUIRED)

add_executable(rimu-notify-listen notify_listener.cpp)
target_link_libraries(rimu-notify-listen PRIVATE rimud_warnings)

# A log played onto vcan at its own rate, paced by CLOCK_MONOTONIC, in 1 ms bursts: 4,000
# frames/s for system_power_cut's 30-slow-disk, and a bus that plays on through system_daemon's
# 70-clock-step (the wall clock stepped under it, which canplayer, paced by gettimeofday, cannot).
add_executable(rimu-paced-can-send paced_can_sender.cpp)
target_link_libraries(rimu-paced-can-send PRIVATE rimud_warnings)

# The negative control of system_power_cut's 30-slow-disk: rimud whose io thread waits for
# every flush's writes and fdatasync (RIMUD_TEST_RECORDER_WAITS_FOR_DISK in recorder.cpp), as
# before issue 17. Its recorder.o comes first, so the library's is not linked. Test build only.
add_executable(rimud-recorder-waits ${PROJECT_SOURCE_DIR}/daemon/app/main.cpp
               ${PROJECT_SOURCE_DIR}/daemon/recorder/recorder.cpp)
target_compile_definitions(rimud-recorder-waits PRIVATE RIMUD_TEST_RECORDER_WAITS_FOR_DISK)
target_link_libraries(rimud-recorder-waits PRIVATE rimu_daemon_app rimud_warnings)

# The negative control of system_daemon's 80-usb-serial-hang-up: rimud whose reopen backoff
# is forgiven by every open (RIMUD_TEST_BACKOFF_RESETS_ON_OPEN in reopening_source.cpp), as
# before issue 17; system_usb_hang_up_control runs it in the guest. Its reopening_source.o
# comes first, so the library's is not linked. Test build only, not built by default.
add_executable(rimud-backoff-resets-on-open EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/daemon/app/main.cpp
               ${PROJECT_SOURCE_DIR}/drivers/transport/reopening_source.cpp)
target_compile_definitions(rimud-backoff-resets-on-open PRIVATE RIMUD_TEST_BACKOFF_RESETS_ON_OPEN)
target_link_libraries(rimud-backoff-resets-on-open PRIVATE rimu_daemon_app rimud_warnings)

add_executable(rimu-health-verdict health_verdict.cpp)
target_link_libraries(rimu-health-verdict PRIVATE nlohmann_json::nlohmann_json rimud_warnings)
target_include_directories(rimu-health-verdict PRIVATE ${PROJECT_SOURCE_DIR})

set(data ${CMAKE_CURRENT_BINARY_DIR}/data)
set(system_daemon_scenarios healthy_static bias_single double_78_same_sign dropout_temporary)
set(system_daemon_data)
foreach(name IN LISTS system_daemon_scenarios ITEMS healthy_static_10s)
  list(APPEND system_daemon_data ${data}/${name}.log ${data}/${name}.truth.json)
endforeach()
list(APPEND system_daemon_data ${data}/mixed-can.log ${data}/mixed-serial.slcan ${data}/slcan-acks.txt
     ${data}/replug-can.log ${data}/replug-serial.slcan ${data}/hangup-serial.slcan ${data}/healthy_static_15s.log
     ${data}/healthy_static_15s.truth.json ${data}/healthy_static_60s.log)
set(scenario_sources)
foreach(name IN ITEMS healthy_static bias_single double_78_same_sign dropout_temporary)
  list(APPEND scenario_sources ${PROJECT_SOURCE_DIR}/tests/scenarios/${name}.toml)
endforeach()
add_custom_command(
  OUTPUT ${system_daemon_data} ${data}/healthy_static_572hz.log
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/make-data.sh $<TARGET_FILE:rimu-sim>
          ${PROJECT_SOURCE_DIR}/tests/scenarios ${data}
  DEPENDS rimu-sim ${CMAKE_CURRENT_SOURCE_DIR}/make-data.sh ${scenario_sources}
  COMMENT "system test: rimu-sim scenarios for system_daemon")
add_custom_target(system_daemon_data ALL DEPENDS ${system_daemon_data} ${data}/healthy_static_572hz.log)
add_dependencies(rimu-health-verdict system_daemon_data)

set(system_daemon_files)
foreach(f IN LISTS system_daemon_data ITEMS ${CMAKE_CURRENT_SOURCE_DIR}/daemon-lib.sh
        ${CMAKE_CURRENT_SOURCE_DIR}/rimud-vcan.toml ${CMAKE_CURRENT_SOURCE_DIR}/rimud-mixed.toml
        ${CMAKE_CURRENT_SOURCE_DIR}/rimud-usb.toml ${CMAKE_CURRENT_SOURCE_DIR}/usb-hang-up-lib.sh
        ${PROJECT_SOURCE_DIR}/drivers/transport/retry_backoff.hpp)
  list(APPEND system_daemon_files --file ${f})
endforeach()

# Under the sanitizers rimud needs 2 to 4 times real time of the guest's emulated CPU (17 s
# for dropout_temporary's 9 s): the vcan steps still hold (the kernel queues for it), but the
# serial ones measure the emulator, not rimud (700 slcan lines read in 16-32 s instead of
# 7 s). So the sanitizer build's guest runs steps 10, 20 and 40 only; docs/system-test.md
# says so. 30-vcan-down-up is left out too: under ASan its outage phase (five rimuctl calls,
# each an ASan start under TCG) outlasted its 15 s log, so nothing was left to come back on.
set(system_daemon_steps ${CMAKE_CURRENT_SOURCE_DIR}/steps)
set(system_daemon_usb --module xhci_pci --module ftdi_sio --usb-serial)
set(system_daemon_mixed --mixed ${CMAKE_CURRENT_SOURCE_DIR}/rimud-mixed.toml bias_single)
if(RIMUD_SANITIZE)
  set(system_daemon_steps ${CMAKE_CURRENT_BINARY_DIR}/steps-sanitize)
  file(REMOVE_RECURSE ${system_daemon_steps})
  foreach(step IN ITEMS 10-readiness 20-scenarios 40-sigkill-recorder)
    configure_file(steps/${step}.sh ${system_daemon_steps}/${step}.sh COPYONLY)
  endforeach()
  set(system_daemon_usb)
  set(system_daemon_mixed)
endif()

set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/system_daemon/artifacts)
add_test(NAME system_daemon
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../system-test.sh
          --name system_daemon
          --work-dir ${CMAKE_CURRENT_BINARY_DIR}/system_daemon
          --cache-dir ${system_guest_cache}
          --steps ${system_daemon_steps}
          --module virtio_pci --module virtio_blk ${system_daemon_usb}
          --artifacts ${artifacts} --timeout 420
          --bin $<TARGET_FILE:rimud> --bin $<TARGET_FILE:rimuctl>
          --bin $<TARGET_FILE:rimu-notify-listen> --bin $<TARGET_FILE:rimu-health-verdict>
          --bin $<TARGET_FILE:rimu-paced-can-send> ${system_daemon_files})
# RUN_SERIAL: the guest plays logs at real time on one emulated CPU; next to other tests
# (CI runs ctest -j) rimud fell behind and the kernel dropped frames for it. Worth ~100 s of
# CI without it, if a quiet machine shows the guest keeps real time beside another
# (docs/performance.md, "CI time"). COST: its seconds in CI on a quiet 2-core machine.
set_tests_properties(system_daemon PROPERTIES LABELS system TIMEOUT 600 RUN_SERIAL TRUE COST 141
                     FIXTURES_SETUP system_daemon_vcan)

# The negative control of system_daemon's 80-usb-serial-hang-up (issue 17 item 6): the same
# hang-ups against rimud-backoff-resets-on-open, whose opens must exceed the bound. Its own
# guest (a minute and a half), so only on request:
#   cmake --build build --target rimud-backoff-resets-on-open
#   ctest --test-dir build -C control -R '^system_usb_hang_up_control$'
if(NOT RIMUD_SANITIZE)
add_test(NAME system_usb_hang_up_control CONFIGURATIONS control
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../system-test.sh
          --name system_usb_hang_up_control
          --work-dir ${CMAKE_CURRENT_BINARY_DIR}/system_usb_hang_up_control
          --cache-dir ${system_guest_cache}
          --steps ${CMAKE_CURRENT_SOURCE_DIR}/usb-hang-up-control
          --module virtio_pci --module virtio_blk --module xhci_pci --module ftdi_sio --usb-serial
          --artifacts ${CMAKE_CURRENT_BINARY_DIR}/system_usb_hang_up_control/artifacts
          --bin $<TARGET_FILE:rimud-backoff-resets-on-open> --bin $<TARGET_FILE:rimuctl>
          --bin $<TARGET_FILE:rimu-notify-listen> --bin $<TARGET_FILE:rimu-health-verdict>
          ${system_daemon_files})
set_tests_properties(system_usb_hang_up_control PROPERTIES LABELS system TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# system_power_cut (issue 17): rimud records onto an ext4 disk in the guest, the host cuts
# the power (QEMU killed) and boots the guest again on the same disk: the recording replays
# and misses at most the flush interval + 1 s. Both boots in one entry; in the second, 4,004
# frames/s (rimu-paced-can-send) to two rimuds at once, recording onto tmpfs and a throttled
# disk (--slow-disk): every frame received, no kernel drops, the same epoch latency p99 (and
# rimud-recorder-waits, the negative control, over the bound). --icount: the guest's clock
# counts its instructions (250 MIPS), so a loaded host slows the run, not the guest's latencies.
# Not in the sanitizer build: it plays at real time, and under ASan rimud needs 2 to 4 times
# the guest's emulated CPU (the reason system_daemon keeps only three steps there).
if(NOT RIMUD_SANITIZE)
add_test(NAME system_power_cut
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../system-test.sh
          --name system_power_cut
          --work-dir ${CMAKE_CURRENT_BINARY_DIR}/system_power_cut
          --cache-dir ${system_guest_cache}
          --steps ${CMAKE_CURRENT_SOURCE_DIR}/power-cut-steps
          --module virtio_pci --module virtio_blk --module ext4 --module crc32c_generic
          --artifacts ${CMAKE_CURRENT_BINARY_DIR}/system_power_cut/artifacts
          --persistent-disk 64 --slow-disk 64 --timeout 540 --icount shift=2,sleep=on,align=off
          --bin $<TARGET_FILE:rimud> --bin $<TARGET_FILE:rimu-notify-listen>
          --bin $<TARGET_FILE:rimuctl> --bin $<TARGET_FILE:rimu-health-verdict>
          --bin $<TARGET_FILE:rimu-paced-can-send> --bin $<TARGET_FILE:rimud-recorder-waits>
          --file ${data}/healthy_static_15s.log --file ${data}/healthy_static_572hz.log
          --file ${CMAKE_CURRENT_SOURCE_DIR}/daemon-lib.sh --file ${CMAKE_CURRENT_SOURCE_DIR}/p99-pair-lib.sh
          --file ${CMAKE_CURRENT_SOURCE_DIR}/rimud-vcan.toml)
# Not RUN_SERIAL: under -icount the guest's clock counts its instructions, so unit tests beside
# it slow the run, not the rates and latencies it checks (docs/performance.md, "CI time").
# RESOURCE_LOCK: the other guests' locks, so that no other guest runs beside it (system_daemon
# is RUN_SERIAL) and nothing new runs beside the systemd guest.
set_tests_properties(system_power_cut PROPERTIES LABELS system TIMEOUT 600 COST 62
                     RESOURCE_LOCK "qemu_guest_systemd;qemu_guest_drivers")
endif()

add_test(NAME system_daemon_replay_agreement
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay-agreement.sh
          --rimud $<TARGET_FILE:rimud> --verdict $<TARGET_FILE:rimu-health-verdict>
          --config ${CMAKE_CURRENT_SOURCE_DIR}/rimud-vcan.toml --data ${data} --artifacts ${artifacts}
          --work-dir ${CMAKE_CURRENT_BINARY_DIR}/replay_agreement
          ${system_daemon_mixed} ${system_daemon_scenarios})
set_tests_properties(system_daemon_replay_agreement PROPERTIES LABELS system TIMEOUT 120
                     FIXTURES_REQUIRED system_daemon_vcan)

# The bound scripts/p99-pair.sh states from its null rounds (docs/robustness.md), on rounds
# worked by hand; no guest.
add_test(NAME system_p99_pair_null
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/p99-pair-null-test.sh ${CMAKE_CURRENT_SOURCE_DIR}/p99-pair-null.py)
set_tests_properties(system_p99_pair_null PROPERTIES LABELS unit)
# 30-slow-disk's bounds are what p99-pair-null.py derives from the null rounds kept.
add_test(NAME system_p99_pair_bound
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/p99-pair-bound-test.sh ${CMAKE_CURRENT_SOURCE_DIR}/p99-pair-null.py
          ${CMAKE_CURRENT_SOURCE_DIR}/power-cut-steps/30-slow-disk.sh ${CMAKE_CURRENT_SOURCE_DIR}/p99-pair-rounds)
set_tests_properties(system_p99_pair_bound PROPERTIES LABELS unit)
