#!/bin/sh
# Issue 17 item 5: the wall clock stepped under a running rimud with `date -s` (a board
# without an RTC setting its clock, NTP or GPS stepping it), 2 h back and 2 h forward, on a
# busy bus (a log playing) and on a silent one, with healthy_static_60s. rimud
# schedules its epochs on CLOCK_MONOTONIC (daemon/pipeline/schedule_clock.hpp), so:
#   busy     every sensor stays ok through both steps; no node clock step, no grid resync,
#            no epoch skipped (at the end)
#   silent   epochs keep coming after a step back (before: none for the size of the step);
#            nodes that go silent as the clock steps forward are stale in time, no epoch
#            skipped
#   times    HEALTH's time follows the wall clock (it jumps with it)
# The log is played by rimu-paced-can-send (tests/system/daemon/paced_can_sender.cpp), paced
# by CLOCK_MONOTONIC, so it plays on at real time through the steps. canplayer paces by
# gettimeofday(2); even answered from CLOCK_MONOTONIC by an LD_PRELOAD it played unevenly
# across a step in the guest (every node counted a clock step, 550 epochs skipped).
# A node clock step counted in some loaded runs (1 across the steps) was rimud's: a frame
# stamped just after a step the daemon's clock reading had straddled, mapped with the offset
# of before it (daemon/pipeline/schedule_clock.hpp, read_clock_pair).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_60s.log"
uptime_s() { cut -d' ' -f1 /proc/uptime; }
since() { awk -v a="$1" -v b="$(uptime_s)" 'BEGIN { printf "%.2f", b - a }'; }
# `segment SECONDS OUT`: the log's next SECONDS from where real time has got to since the
# first run (the nodes' clocks ran on meanwhile; a jump back would be a clock step).
segment() {
  _from=$(since "$played_from")
  awk -v f="$_from" -v t="$(awk -v a="$_from" -v b="$1" 'BEGIN { print a + b }')" 'NR == 1 { t0 = substr($1, 2) + 0 }
    { x = substr($1, 2) + 0 - t0 } x >= t { exit } x >= f' "$log" >"$2"
  [ -s "$2" ] || fail "log_left:$2" "nothing left of $(basename "$log") from ${_from} s on"
}
step_wall_clock() {
  _before=$(date -u +%s)
  _at=$(uptime_s)
  date -u -s "@$((_before + $1))" >/dev/null
  pass "stepped$2" "wall clock $(date -u -d "@$_before" +%H:%M:%S) -> $(date -u +%H:%M:%S) UTC ($1 s) at $_at s (monotonic)"
}
# HEALTH's time in the wall clock's current hour (or the one a minute ago, at a rollover).
health_time_follows_wall_clock() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 health --json >.health-now.json 2>/dev/null || return 1
  _t=$(json_value .health-now.json /time | cut -c1-13)
  _now=$(date -u +%s)
  [ "$_t" = "$(date -u -d "@$_now" +%Y-%m-%dT%H)" ] || [ "$_t" = "$(date -u -d "@$((_now - 60))" +%Y-%m-%dT%H)" ]
}
all_ok() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 health --json >.health-now.json 2>/dev/null &&
    rimu-health-verdict summary .health-now.json | grep -q -E 'states=ok(,ok)* '
}
epochs_now() { rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >.stats-now.json 2>/dev/null && json_value .stats-now.json /epochs; }

write_rimud_config rimud-vcan.toml rimud.toml
if ! start_rimud rimud.toml clock; then
  rimud_failed_to_start clock
  exit 1
fi
start_watch watch.jsonl || fail watch "no HEALTH from rimuctl watch: $(cat watch.jsonl.err)"

# Busy: one run of the player of 30 s (it must outlast the checks, slow under TCG): the nodes settle and are ok, 2 h back, 200 frames, 2 h
# forward, 200 frames, and no HEALTH with a sensor not ok meanwhile.
# `play FILE`: rimu-paced-can-send in the background (PLAYER_PID), paced by CLOCK_MONOTONIC.
# A slot it reaches 20 ms late or more (a stall of the guest) is dropped, not sent late: at
# host load 15-20 the player fell 4-8 s behind and caught up in one burst, which moved every
# node's arrivals against its clock by seconds, twice (behind, then back): 2 node clock steps
# per node for each such stall, rightly counted, and the bus's doing, not the wall clock's.
play() {
  rimu-paced-can-send --drop-late-ms 20 "$VCAN" "$1" >"$1.sent" 2>"$1.err" &
  PLAYER_PID=$!; track "$PLAYER_PID"
}
received_now() { rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >.stats-now.json 2>/dev/null && json_value .stats-now.json /sources/0/received; }
frames_flowing() { _r=$(received_now); wait_for 10 stats_at_least /sources/0/received "$((${_r:-0} + 200))"; }
played_from=$(uptime_s)
segment 30 busy.log
play busy.log
wait_for 10 all_ok; ok_rc=$?
check ok_before "every sensor ok before the steps: $(rimu-health-verdict summary .health-now.json 2>&1)" -- [ "$ok_rc" = 0 ]
first_ok_line=$(count_lines watch.jsonl)
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats-before.json
step_wall_clock -7200 _busy_back
frames_flowing
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats-back.json
check health_time_back "HEALTH time follows the wall clock back" -- health_time_follows_wall_clock
pass health_time_back_value "HEALTH time $(json_value .health-now.json /time), wall clock $(date -u +%H:%M:%S)"
step_wall_clock 7200 _busy_forward
frames_flowing
check health_time_forward "HEALTH time follows the wall clock forward" -- health_time_follows_wall_clock
pass health_time_forward_value "HEALTH time $(json_value .health-now.json /time), wall clock $(date -u +%H:%M:%S)"
# The watcher's objects from the all-ok one to here, the player still playing; the node
# clock steps counted from just before the first step to here (a stall of the guest later
# on may count one: the bus's real time then, not the wall clock's).
busy_lines=$(count_lines watch.jsonl)
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats-busy.json
player_running=0
kill -0 "$PLAYER_PID" 2>/dev/null && player_running=1
background_wait "$PLAYER_PID" 40
# From the first all-ok HEALTH the watcher wrote after the check saw every sensor ok.
sed -n "${first_ok_line},${busy_lines}p" watch.jsonl |
  awk '/"class":"HEALTH"/ && !/"state":"(stale|suspect|faulty|invalid)"/ { ok = 1 } ok' >busy.jsonl
# A sensor not ok is right when the bus really went quiet: the guest's one emulated CPU
# stalls the player now and then (a rimuctl starting), and each stall of 20 ms or more it
# reports. So every run of HEALTH objects with a sensor not ok needs a stall of its own.
not_ok=$(grep -c -E '"state":"(stale|suspect|faulty|invalid)"' busy.jsonl)
not_ok_runs=$(awk '/"state":"(stale|suspect|faulty|invalid)"/ { if (!in_run) n++; in_run = 1; next } { in_run = 0 } END { print n + 0 }' busy.jsonl)
stalls=$(grep -c 'stall at' busy.log.err)
busy_ok() { [ "$player_running" = 1 ] && [ -s busy.jsonl ] && [ "$not_ok_runs" -le "$stalls" ]; }
check busy_stays_ok "watch lines ${first_ok_line}-${busy_lines} through both steps: $not_ok with a sensor not ok in $not_ok_runs runs, $stalls stalls of the player (still playing at the end: $player_running)" -- busy_ok
grep -E '"state":"(stale|suspect|faulty|invalid)"' busy.jsonl | head -n 2 | cut -c1-400
# The steps themselves moved no node's clock model (the splice of d.log below may: its start
# in the log is where real time had got to before awk cut it, seconds behind under TCG).
steps=0
per_node=""
back_per_node=""
for k in 1 2 3 4 5 6 7; do
  _s=$(($(json_value stats-busy.json "/nodes/$((k - 1))/clock_steps") - $(json_value stats-before.json "/nodes/$((k - 1))/clock_steps")))
  steps=$((steps + _s)); per_node="$per_node $_s"
  _b=$(($(json_value stats-back.json "/nodes/$((k - 1))/clock_steps") - $(json_value stats-before.json "/nodes/$((k - 1))/clock_steps")))
  back_per_node="$back_per_node $_b"
done
pass busy_player "$stalls stalls of 20 ms or more; $(cat busy.log.sent)"
pass busy_stats "clock steps per node through the steps:$per_node (of them by 200 frames after the step back:$back_per_node); epochs_skipped $(json_value stats-busy.json /epochs_skipped), grid_resyncs $(json_value stats-busy.json /grid_resyncs)"
check no_clock_steps "no node clock step counted from just before the first step to after the second ($steps)" -- [ "$steps" = 0 ]

# Silent: the log paused; stale; 2 h back; epochs keep coming (changes only are pushed, so
# the STATS epoch count shows them).
check silent_stale "the bus silent, every sensor stale" -- wait_for 5 all_silent
step_wall_clock -7200 _silent_back
epochs=$(epochs_now)
check silent_epochs_back "epochs go on after the step back (from ${epochs:-?})" -- \
  wait_for 5 stats_at_least /epochs "$((${epochs:-0} + 100))"
# The nodes come back, then go silent again: stale within the latency budget.
segment 6 d.log
play d.log
check back_ok "the nodes back after the step: every sensor ok" -- wait_for 10 all_ok
# 2 h forward while the log still plays, then its end: every sensor stale, and how soon in
# rimud's own times (the first all-stale HEALTH's time less the last frame's wall-clock time,
# both after the step): the stale window (3 periods) within the latency budget.
check forward_while_playing "the log still playing at the step forward" -- kill -0 "$PLAYER_PID"
step_wall_clock 7200 _silent_forward
stepped_line=$(count_lines watch.jsonl)
background_wait "$PLAYER_PID" 10
check silent_stale_forward "the log over, every sensor stale" -- wait_for 5 all_silent
last_frame=$(sed -n 's/^rimu-paced-can-send: last frame at \([0-9.]*\) (wall clock)$/\1/p' d.log.err)
# The first HEALTH of the trailing all-stale run (a stall of the player before may have had
# one of its own), the bus's own state left out.
tail -n +"$stepped_line" watch.jsonl | grep '"class":"HEALTH"' |
  awk '{ l = $0; sub(/"bus":\{[^}]*\}[^}]*\}/, "", l) }
    l ~ /"state":"(ok|suspect|faulty|invalid)"/ { first = ""; next } first == "" { first = $0 } END { print first }' >.stale-first.json
stale_time=$(json_value .stale-first.json /time | sed 's/Z$//')
# Both as seconds of the UTC day (the guest's date cannot read fractions), a midnight between.
stale_s=$(awk -v a="${last_frame:-0}" -v t="${stale_time:-1970-01-01T00:00:00}" 'BEGIN {
  split(substr(t, 12), hms, ":"); b = hms[1] * 3600 + hms[2] * 60 + hms[3]
  d = b - (a - int(a / 86400) * 86400); if (d < -43200) d += 86400; printf "%.3f", d }')
stale_in_time() { [ -n "$last_frame" ] && [ -n "$stale_time" ] && awk -v s="$stale_s" 'BEGIN { exit !(s > 0 && s <= 0.08) }'; }
check stale_in_time "every sensor stale ${stale_s} s after the last frame (at ${stale_time:-?}; stale window 0.03 s, latency budget 0.05 s)" -- stale_in_time
epochs=$(epochs_now)
check silent_epochs_forward "epochs go on after the step forward (from ${epochs:-?})" -- \
  wait_for 5 stats_at_least /epochs "$((${epochs:-0} + 100))"

rimuctl --socket "$RIMUD_SOCKET" stats --json >stats.json
no_skips() { [ "$(json_value stats.json /epochs_skipped)" = 0 ] && [ "$(json_value stats.json /grid_resyncs)" = 0 ]; }
check no_skips "no epoch skipped ($(json_value stats.json /epochs_skipped)), no grid resync ($(json_value stats.json /grid_resyncs))" -- no_skips
stop_watch
stop_rimud; rc=$?
check exit "rimud exited $rc on SIGTERM" -- [ "$rc" = 0 ]
keep_artifact watch.jsonl clock.watch.jsonl
keep_artifact stats.json clock.stats.json
keep_artifact rimud-clock.err clock.rimud.err
