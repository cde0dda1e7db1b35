#!/bin/sh
# Issue 7: one rimud, two kinds of source. Node 7 comes through a serial slcan adapter on
# the 16550 ttyS1 (libserialport; the host plays the adapter: it answers the set-up and
# sends bias_single's slcan lines of that node at their timestamps' pace), the other six
# through vcan0 (canplayer). The final health must be the truth's and the same
# as the all-CAN run of the same scenario (step 20).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"

# Queued before rimud starts, so the set-up it sends is not missed.
host_request serial-expect setup 'C\rS8\rO\r' 60
host_request serial-send slcan-acks.txt

# Under TCG the guest pays for every received byte and every UART interrupt; on a loaded
# host ttyS1 read 700 lines in 14.6 s instead of 7 s at the 16550A's default trigger level
# (8 bytes). Interrupting at 14 bytes (QEMU then hands the guest 14 at a time) halves that.
echo 14 >/sys/class/tty/ttyS1/rx_trig_bytes 2>/dev/null
pass rx_trigger "ttyS1 receive FIFO trigger: $(cat /sys/class/tty/ttyS1/rx_trig_bytes 2>/dev/null || echo unknown) bytes"

write_rimud_config rimud-mixed.toml rimud.toml mixed
if ! start_rimud rimud.toml mixed; then
  rimud_failed_to_start mixed
  exit 1
fi
start_watch watch.jsonl || fail watch "no HEALTH from rimuctl watch: $(cat watch.jsonl.err)"
if ! wait_for 60 stats_is /sources/1/state up; then
  fail serial_up "slcan source on ttyS1 not up in 60 s: $(json_value .stats-now.json /sources/1)"
fi
# The two halves start together: the host acts on the console line within its 50 ms poll,
# canplayer starts at once. They must overlap: the fault (node 3, CAN, at 5 s) is isolated
# with node 7 still in use.
host_request serial-play mixed-serial.slcan
canplayer -I "$SYSTEM_FILES/mixed-can.log" "$VCAN=can0" 2>canplayer.err; play_rc=$?
check played "canplayer played $(count_lines "$SYSTEM_FILES/mixed-can.log") frames (rc=$play_rc $(head -c 100 canplayer.err))" -- [ "$play_rc" = 0 ]
# The sanitizer build needs more emulated CPU than real time gives it (17 s for dropout's
# 9 s in step 20): then rimud is still reading both halves when canplayer ends, and the
# kernel and QEMU hold what it has not read. It is judged once it has read everything.
drained() { stats_at_least /nodes/0/samples 700 && stats_at_least /nodes/6/samples 700; }
check drained "rimud read all 700 samples of nodes 1 and 7" -- wait_for 60 drained
check silence "both halves over, the nodes go stale" -- wait_for 10 all_silent
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats.json
stop_watch
stop_rimud; rc=$?
check exit "rimud exited $rc on SIGTERM" -- [ "$rc" = 0 ]
host_request serial-expect close 'C\r' 10

samples7=$(json_value stats.json /nodes/6/samples)
check serial_samples "node 7 through ttyS1: $samples7 samples of 700, source $(json_value stats.json /sources/1/state), opened $(json_value stats.json /sources/1/opens)x, lost $(json_value stats.json /nodes/6/lost), malformed lines $(json_value stats.json /sources/1/malformed)" -- \
  [ "${samples7:-0}" -ge 690 ]
# The serial half must have kept real time, or the comparison says nothing about rimud: a
# node seconds behind the others is not the scenario (its timestamps span 6.99 s).
span() { awk -v i="$2" '$2 == i { t = substr($1, 2, length($1) - 2) + 0; if (!n++) a = t; b = t } END { printf "%.2f", b - a }' "$1"; }
serial_span=$(span mixed.frames.log ttyS1)
kept_pace() { awk -v s="$serial_span" 'BEGIN { exit !(s > 6.5 && s < 7.5) }'; }
check serial_kept_pace "node 7's 700 lines read over $serial_span s (sent over 6.99 s), vcan0's frames over $(span mixed.frames.log vcan0) s" -- kept_pace
samples1=$(json_value stats.json /nodes/0/samples)
check can_samples "node 1 through vcan0: $samples1 samples of 700, kernel drops $(json_value stats.json /drops/kernel)" -- \
  [ "${samples1:-0}" -ge 690 ]
if rimu-health-verdict before-silence watch.jsonl >mixed.final.json 2>final.err; then
  verdict truth truth "$SYSTEM_FILES/bias_single.truth.json" mixed.final.json
  if [ -f "$SYSTEM_ARTIFACTS/bias_single.final.json" ]; then
    verdict same_as_all_can same "$SYSTEM_ARTIFACTS/bias_single.final.json" mixed.final.json
  else
    fail same_as_all_can "no final health of the all-CAN bias_single run (step 20)"
  fi
  keep_artifact mixed.final.json bias_single.mixed.final.json
else
  fail truth "no final HEALTH: $(cat final.err)"
fi
keep_artifact mixed.frames.log bias_single.mixed.frames.log
keep_artifact watch.jsonl bias_single.mixed.watch.jsonl
keep_artifact rimud-mixed.err bias_single.mixed.rimud.err
