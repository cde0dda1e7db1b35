#!/bin/sh
# Issue 4, (b): vcan0 goes down in the middle of a reception and comes back. The source must
# say it is down (the kernel's ENETDOWN), keep retrying without the process restarting, and
# receive again once the interface is up: no frame lost or doubled around the outage.
. "$SYSTEM_STEP_LIB"
log="$SYSTEM_FILES/samples.log"
frames=$(count_lines "$log")
half=$((frames / 2))
head -n "$half" "$log" >first.log
tail -n +"$((half + 1))" "$log" >second.log

rimu-frame-capture --socketcan "$VCAN" --frames "$frames" --seconds 90 --retry-max-ms 400 \
  --output capture.log --events events.log &
capture_pid=$!; track "$capture_pid"
if ! wait_for 20 grep -q 'state=up' events.log; then
  fail ready "capture not up on $VCAN after 20 s: $(cat events.log 2>/dev/null | tr '\n' ' ')"
  exit 1
fi

canplayer -I first.log "$VCAN=can0"
check first_half "first $half frames arrived before the outage" -- wait_for 20 lines_at_least capture.log "$half"

ip link set "$VCAN" down
check down_reported "source reported the interface down (ENETDOWN)" -- \
  wait_for 10 grep -q 'state=retrying .*error=vcan0: interface went away: Network is down' events.log
sleep 1
check retries_while_down "reopen attempts while down say why" -- \
  grep -q 'state=retrying .*error=vcan0: interface is down' events.log
check same_process "capture still running through the outage" -- kill -0 "$capture_pid"

ip link set "$VCAN" up
check resumed "source up again after ip link set up" -- \
  wait_for 10 matches_at_least events.log 'state=up' 2
canplayer -I second.log "$VCAN=can0"
background_wait "$capture_pid" 60; capture_rc=$?
check capture_exit "capture stopped after $frames frames (rc=$capture_rc)" -- [ "$capture_rc" = 0 ]

compare_frames all_frames_across_outage "$log" capture.log
expect_field reopened_once events.log summary opens 2
expect_field up_at_end events.log summary state up
