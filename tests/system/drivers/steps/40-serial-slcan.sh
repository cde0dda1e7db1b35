#!/bin/sh
# Issue 4, (c): the serial slcan source on a real 16550 UART (ttyS1), through libserialport,
# at 115200 8N1. The host sees the adapter set-up (C, S8, O), answers as an adapter would and
# sends frames without and with the 4-digit timestamp, plus a malformed line, an RTR and an
# extended frame. The capture must hold exactly those frames and decode the samples right.
. "$SYSTEM_STEP_LIB"
expected="$SYSTEM_FILES/slcan-expected.log"
frames=$(count_lines "$expected")

rimu-frame-capture --serial "$SERIAL_TTY" --baud 115200 --frames "$frames" --seconds 30 \
  --output capture.log --events events.log --samples samples.txt &
capture_pid=$!; track "$capture_pid"
host_request serial-expect setup 'C\rS8\rO\r' 30
host_request serial-send slcan-feed.txt 1

if wait_for 20 grep -q 'state=up' events.log; then
  settings=$(stty -F "$SERIAL_TTY" -a 2>/dev/null | tr -s '\n;' '  ')
  check baud_115200 "port at 115200 baud" -- [ "$(stty -F "$SERIAL_TTY" speed)" = 115200 ]
  check raw_mode "port in raw mode (no canonical input, no echo): $settings" -- \
    sh -c "stty -F $SERIAL_TTY -a 2>/dev/null | grep -q -- '-icanon' && stty -F $SERIAL_TTY -a 2>/dev/null | grep -q -- '-echo '"
else
  fail ready "serial source not up after 20 s: $(cat events.log 2>/dev/null | tr '\n' ' ')"
fi
background_wait "$capture_pid" 60; capture_rc=$?
check capture_exit "capture stopped after $frames frames (rc=$capture_rc)" -- [ "$capture_rc" = 0 ]
# The source sends C (close) when it stops.
host_request serial-expect close 'C\r' 10

compare_frames frames_as_sent "$expected" capture.log
cut -d' ' -f1,3- samples.txt >decoded.txt
compare_lines decoded_samples "$SYSTEM_FILES/expected-samples.txt" decoded.txt "decoded samples"
expect_field opened_once events.log summary opens 1
expect_field no_failures events.log summary failures 0
expect_field adapter_oks events.log summary slcan_acks 3
expect_field malformed_line_dropped events.log summary slcan_dropped 1
expect_field rtr_frame events.log decoded remote_frames 1
expect_field extended_frame events.log decoded extended_frames 1
grep -v '^status' events.log | sed 's/^/  /'
