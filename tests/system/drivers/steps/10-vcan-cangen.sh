#!/bin/sh
# Issue 4, (a): cangen's random frames on vcan0, caught at the same time by our SocketCAN
# source and by can-utils' candump. Both read the same kernel, so they must agree on every
# frame and, since both take the kernel's receive timestamp, on every microsecond.
. "$SYSTEM_STEP_LIB"
frames=200

candump -L -n "$frames" "$VCAN" >candump.log 2>candump.err &
candump_pid=$!; track "$candump_pid"
rimu-frame-capture --socketcan "$VCAN" --frames "$frames" --seconds 60 \
  --output capture.log --events events.log &
capture_pid=$!; track "$capture_pid"
if ! wait_for 20 receivers_at_least "$VCAN" 2; then
  fail ready "capture and candump not both bound to $VCAN after 20 s: $(cat events.log candump.err 2>/dev/null | tr '\n' ' ')"
  exit 1
fi

cangen "$VCAN" -n "$frames" -g 1 -I 101 -L 8 2>cangen.err
check cangen "cangen -n $frames -g 1 -I 101 -L 8" -- [ $? = 0 ]
background_wait "$capture_pid" 60; capture_rc=$?
check capture_exit "capture stopped after $frames frames (rc=$capture_rc)" -- [ "$capture_rc" = 0 ]
background_wait "$candump_pid" 20; candump_rc=$?
check candump_exit "candump -n $frames finished (rc=$candump_rc)" -- [ "$candump_rc" = 0 ]

compare_frames same_frames_as_candump candump.log capture.log
compare_stamped_frames same_kernel_timestamps_as_candump candump.log capture.log
bad=$(frames_of capture.log | grep -cv '^101#[0-9A-F]\{16\}$')
check cangen_shape "every frame is 101#<8 bytes> as cangen -I 101 -L 8 sends ($bad are not)" -- [ "$bad" = 0 ]
expect_field no_kernel_drops events.log summary kernel_drops 0
expect_field no_malformed events.log summary malformed 0
expect_field kernel_timestamps events.log summary without_kernel_time 0
expect_field one_open events.log summary opens 1
