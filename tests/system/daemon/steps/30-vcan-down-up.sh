#!/bin/sh
# Issue 7: `ip link set vcan0 down` while canplayer plays a healthy log into rimud, then
# `up`: rimud reports the source down (STATS sources[0], HEALTH bus), answers on its socket
# all the while, reopens the source itself, and the nodes come back ok on the rest of the log.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_15s.log"
uptime_s() { cut -d' ' -f1 /proc/uptime; }

write_rimud_config rimud-vcan.toml rimud.toml
if ! start_rimud rimud.toml downup; then
  rimud_failed_to_start downup
  exit 1
fi
start_watch watch.jsonl || fail watch "no HEALTH from rimuctl watch: $(cat watch.jsonl.err)"
played_from=$(uptime_s)
canplayer -I "$log" "$VCAN=can0" 2>canplayer.err &
player_pid=$!; track "$player_pid"
check receiving "rimud receives before the outage" -- wait_for 20 stats_at_least /sources/0/received 700
sleep 2

ip link set "$VCAN" down
check source_reported_down "STATS sources[0] not up, saying why: $(json_value .stats-now.json /sources/0/error)" -- \
  wait_for 10 stats_is /sources/0/state retrying
check health_bus_down "HEALTH bus.state is down" -- wait_for 10 health_is /bus/state down
answers=0
for i in 1 2 3 4 5; do
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 health --json >during-$i.json 2>/dev/null && answers=$((answers + 1))
  sleep 0.2
done
check serves_while_down "rimuctl answered $answers of 5 health requests while $VCAN was down" -- [ "$answers" = 5 ]
check still_running "rimud is the same process through the outage" -- kill -0 "$RIMUD_PID"
# canplayer's own write fails with ENETDOWN; the rest of the log is played after the outage.
background_wait "$player_pid" 5; player_rc=$?
pass player_stopped "canplayer during the outage: rc=$player_rc $(head -c 100 canplayer.err | tr '\n' ' ')"

ip link set "$VCAN" up
# The rest of the log from where real time has got to: the nodes' clocks run on through the
# outage (a jump would be a clock step, and 2 s of settling again).
skip_s=$(awk -v a="$played_from" -v b="$(uptime_s)" 'BEGIN { printf "%.2f", b - a }')
awk -v s="$skip_s" 'NR == 1 { t0 = substr($1, 2) + 0 } substr($1, 2) + 0 >= t0 + s' "$log" >after.log
pass rest_of_log "$(count_lines after.log) frames from ${skip_s} s on, after the outage"
check source_reopened "rimud reopened $VCAN after ip link set up" -- wait_for 20 stats_is /sources/0/state up
canplayer -I after.log "$VCAN=can0"
check nodes_silent_after "the log over, nodes go stale" -- wait_for 10 all_silent
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats.json
stop_watch
stop_rimud; rc=$?
check exit "rimud exited $rc on SIGTERM" -- [ "$rc" = 0 ]

expect_opens() { [ "$(json_value stats.json /sources/0/opens)" -ge 2 ]; }
check opened_again "source opened $(json_value stats.json /sources/0/opens) times (once more after up)" -- expect_opens
after_outage watch.jsonl '"name":"vcan0","state":"retrying"' after-outage.jsonl
if rimu-health-verdict before-silence after-outage.jsonl >final.json 2>final.err; then
  verdict nodes_back_ok truth "$SYSTEM_FILES/healthy_static_15s.truth.json" final.json
  check bus_ok_at_end "HEALTH bus.state ok at the end" -- [ "$(json_value final.json /bus/state)" = ok ]
else
  fail nodes_back_ok "no final HEALTH: $(cat final.err)"
fi
grep -o '"error":"[^"]*"' .stats-now.json 2>/dev/null | head -n 2 | sed 's/^/  /'
keep_artifact watch.jsonl downup.watch.jsonl
keep_artifact stats.json downup.stats.json
keep_artifact rimud-downup.err downup.rimud.err
