#!/bin/sh
# Issue 4, (a) with known frames: canplayer replays a log made on the host from protocol.md
# (make-frames.py: 140 samples of 7 nodes plus an RTR, a wrong DLC, an unknown and an
# extended identifier, a CAN FD frame and an error frame). Our capture must hold exactly
# those frames, agree with candump, and decode the samples to the values the host computed.
. "$SYSTEM_STEP_LIB"
log="$SYSTEM_FILES/frames.log"
frames=$(count_lines "$log")

# ,0:0 = every frame; #FFFFFFFF = every error class (candump shows no error frames otherwise).
candump -L -n "$frames" "$VCAN,0:0,#FFFFFFFF" >candump.log 2>candump.err &
candump_pid=$!; track "$candump_pid"
rimu-frame-capture --socketcan "$VCAN" --frames "$frames" --seconds 60 \
  --output capture.log --events events.log --samples samples.txt &
capture_pid=$!; track "$capture_pid"
if ! wait_for 20 receivers_at_least "$VCAN" 2; then
  fail ready "capture and candump not both bound to $VCAN after 20 s: $(cat events.log candump.err 2>/dev/null | tr '\n' ' ')"
  exit 1
fi

canplayer -I "$log" "$VCAN=can0" 2>canplayer.err
check canplayer "canplayer -I frames.log $VCAN=can0 ($frames frames)" -- [ $? = 0 ]
background_wait "$capture_pid" 60; capture_rc=$?
check capture_exit "capture stopped after $frames frames (rc=$capture_rc)" -- [ "$capture_rc" = 0 ]
background_wait "$candump_pid" 20; candump_rc=$?
check candump_exit "candump -n $frames finished (rc=$candump_rc)" -- [ "$candump_rc" = 0 ]

compare_frames frames_as_played "$log" capture.log
compare_frames same_frames_as_candump candump.log capture.log
compare_stamped_frames same_kernel_timestamps_as_candump candump.log capture.log
cut -d' ' -f1,3- samples.txt >decoded.txt
compare_lines decoded_samples "$SYSTEM_FILES/expected-samples.txt" decoded.txt "decoded samples"
expect_field samples events.log decoded samples 140
expect_field no_value_sample events.log decoded no_value 1
expect_field error_frame events.log decoded error_frames 1
expect_field bus_state_saw_error_frame events.log decoded bus_error_frames 1
expect_field fd_frame events.log decoded fd_frames 1
expect_field rtr_frame events.log decoded remote_frames 1
expect_field extended_frame events.log decoded extended_frames 1
expect_field unknown_id events.log decoded unknown_id 1
expect_field wrong_length events.log decoded wrong_length 1
expect_field no_kernel_drops events.log summary kernel_drops 0
expect_field kernel_timestamps events.log summary without_kernel_time 0
