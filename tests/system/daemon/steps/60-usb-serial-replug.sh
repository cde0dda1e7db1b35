#!/bin/sh
# Issue 8's catalogue row "a serial port that vanishes and returns": node 7's slcan adapter
# is a USB serial device (QEMU usb-serial on xHCI, ftdi_sio in the guest: /dev/ttyUSB0).
# The host unplugs it mid-run (device_del through QEMU's monitor) and plugs it back: rimud
# reports the source gone and node 7 stale, keeps running and answering, reopens the port
# when it is back (it sends the adapter set-up again) and node 7 reads and ends ok.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
usb=/dev/ttyUSB0

host_request usb-serial-expect setup 'C\rS8\rO\r' 60
host_request usb-serial-send slcan-acks.txt
if ! wait_for 30 test -c "$usb"; then
  fail adapter "no $usb after 30 s: $(dmesg | grep -i -E 'usb|ftdi' | tail -n 3 | tr '\n' ' ')"
  exit 1
fi
pass adapter "$(dmesg | grep -m1 -o 'FTDI USB Serial Device converter now attached to ttyUSB0')"

write_rimud_config rimud-usb.toml rimud.toml
if ! start_rimud rimud.toml usb; then
  rimud_failed_to_start usb
  exit 1
fi
start_watch watch.jsonl || fail watch "no HEALTH from rimuctl watch: $(cat watch.jsonl.err)"
wait_for 30 stats_is /sources/1/state up || fail usb_up "slcan source on $usb not up: $(json_value .stats-now.json /sources/1)"
host_request usb-serial-play replug-serial.slcan
canplayer -I "$SYSTEM_FILES/replug-can.log" "$VCAN=can0" &
player_pid=$!; track "$player_pid"
sleep 3
check reading "node 7 samples arrive through $usb" -- stats_at_least /nodes/6/samples 100

# The host plugs it back 3 s later by itself: under TCG on a loaded host the guest's own
# checks took 9 s, and the outage's length should not depend on them. What rimud said
# meanwhile is in the watcher's HEALTH objects (pushed on every change).
host_request usb-serial-unplug 3
check port_gone "$usb removed by the kernel" -- wait_for 20 eval "[ ! -e $usb ]"
if rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >gone.json 2>gone.err; then
  pass serves_while_gone "rimuctl answered with the adapter away: sources[1] $(json_value gone.json /sources/1/state), $(json_value gone.json /sources/1/error)"
else
  fail serves_while_gone "rimuctl stats with the adapter away: $(cat gone.err)"
fi
check still_running "rimud is the same process" -- kill -0 "$RIMUD_PID"
samples_gone=$(json_value gone.json /nodes/6/samples)

host_request usb-serial-expect setup_again 'C\rS8\rO\r' 60
host_request usb-serial-send slcan-acks.txt
check port_back "$usb back" -- wait_for 30 test -c "$usb"
check source_reopened "rimud reopened $usb by itself" -- wait_for 30 stats_is /sources/1/state up
background_wait "$player_pid" 30; player_rc=$?
check played "canplayer played nodes 1..6 (rc=$player_rc)" -- [ "$player_rc" = 0 ]
check silence "the log over, nodes go stale" -- wait_for 10 all_silent
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats.json
stop_watch
stop_rimud; rc=$?
check exit "rimud exited $rc on SIGTERM" -- [ "$rc" = 0 ]

samples_end=$(json_value stats.json /nodes/6/samples)
# At least 2 s of node 7 after the return: enough for its clock to settle and FDI to use it.
more_after() { [ "${samples_end:-0}" -ge $((samples_gone + 200)) ]; }
check reads_again "node 7: $samples_gone samples when the adapter went, $samples_end at the end" -- more_after
opens_twice() { [ "$(json_value stats.json /sources/1/opens)" -ge 2 ]; }
check opened_again "source opened $(json_value stats.json /sources/1/opens) times, $(json_value stats.json /sources/1/failures) failures" -- opens_twice
after_outage watch.jsonl '"name":"ttyUSB0","state":"retrying"' after-outage.jsonl
if rimu-health-verdict before-silence after-outage.jsonl >final.json 2>final.err; then
  verdict node7_back_ok truth "$SYSTEM_FILES/healthy_static_15s.truth.json" final.json
else
  fail node7_back_ok "no final HEALTH: $(cat final.err)"
fi
# The outage as the watcher saw it (JSON keys are sorted: a source is error, level, name,
# state; a sensor ... id, in_use, isolations, onset, reason, since, state).
gone_line=$(grep -n -m1 '"name":"ttyUSB0","state":"retrying"' watch.jsonl | cut -d: -f1)
back_line=$(awk -v g="${gone_line:-0}" 'NR > g && g > 0 && /"name":"ttyUSB0","state":"up"/ { print NR; exit }' watch.jsonl)
check reported_gone "HEALTH bus: $(grep -m1 -o '"error":"[^"]*","level":"[a-z_]*","name":"ttyUSB0","state":"retrying"' watch.jsonl)" -- \
  [ -n "$gone_line" ]
check node7_stale "HEALTH sensor 7 stale while its adapter was away" -- \
  grep -q -E '"id":7,"in_use":false,"isolations":0,"onset":null,"reason":"no_data","since":"[^"]*","state":"stale"' watch.jsonl
check reported_back "HEALTH bus: ttyUSB0 up again (object $back_line after $gone_line)" -- [ -n "$back_line" ]
keep_artifact watch.jsonl usb-replug.watch.jsonl
keep_artifact rimud-usb.err usb-replug.rimud.err
