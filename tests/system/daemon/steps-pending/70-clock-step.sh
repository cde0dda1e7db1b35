#!/bin/sh
# Issue 17 item 5: the wall clock stepped under a running rimud with `date -s` (a board
# without an RTC setting its clock, NTP or GPS stepping it), 2 h back and 2 h forward, on a
# busy bus (canplayer playing) and on a silent one, with healthy_static_60s. rimud
# schedules its epochs on CLOCK_MONOTONIC (daemon/pipeline/schedule_clock.hpp), so:
#   busy     every sensor stays ok through both steps; no node clock step, no grid resync,
#            no epoch skipped (at the end)
#   silent   epochs keep coming after a step back (before: none for the size of the step);
#            nodes that go silent as the clock steps forward are stale in time, no epoch
#            skipped
#   times    HEALTH's time follows the wall clock (it jumps with it)
# canplayer paces itself by gettimeofday(2): here it runs with monotonic_pacing.so preloaded
# (tests/system/daemon/monotonic_pacing.cpp), so it plays on at real time through the steps.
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
  date -u -s "@$((_before + $1))" >/dev/null
  pass "stepped$2" "wall clock $(date -u -d "@$_before" +%H:%M:%S) -> $(date -u +%H:%M:%S) UTC ($1 s)"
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

# Busy: one canplayer run of 30 s (it must outlast the checks, slow under TCG): the nodes settle and are ok, 2 h back, 200 frames, 2 h
# forward, 200 frames, and no HEALTH with a sensor not ok meanwhile.
# `play FILE`: canplayer in the background (PLAYER_PID).
play() {
  LD_PRELOAD="$SYSTEM_FILES/monotonic_pacing.so" canplayer -I "$1" "$VCAN=can0" 2>"$1.err" &
  PLAYER_PID=$!; track "$PLAYER_PID"
}
received_now() { rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >.stats-now.json 2>/dev/null && json_value .stats-now.json /sources/0/received; }
frames_flowing() { _r=$(received_now); wait_for 10 stats_at_least /sources/0/received "$((${_r:-0} + 200))"; }
# The preload takes: canplayer's gettimeofday binds to monotonic_pacing.so.
preload_binds() {
  LD_PRELOAD="$SYSTEM_FILES/monotonic_pacing.so" LD_BIND_NOW=1 LD_DEBUG=bindings canplayer -h 2>&1 |
    grep -q 'monotonic_pacing.so.*gettimeofday'
}
check preload "canplayer's gettimeofday comes from monotonic_pacing.so" -- preload_binds
played_from=$(uptime_s)
segment 30 busy.log
play busy.log
wait_for 10 all_ok; ok_rc=$?
check ok_before "every sensor ok before the steps: $(rimu-health-verdict summary .health-now.json 2>&1)" -- [ "$ok_rc" = 0 ]
first_ok_line=$(count_lines watch.jsonl)
step_wall_clock -7200 _busy_back
frames_flowing
check health_time_back "HEALTH time follows the wall clock back" -- health_time_follows_wall_clock
pass health_time_back_value "HEALTH time $(json_value .health-now.json /time), wall clock $(date -u +%H:%M:%S)"
step_wall_clock 7200 _busy_forward
frames_flowing
check health_time_forward "HEALTH time follows the wall clock forward" -- health_time_follows_wall_clock
pass health_time_forward_value "HEALTH time $(json_value .health-now.json /time), wall clock $(date -u +%H:%M:%S)"
# The watcher's objects from the all-ok one to here, canplayer still playing.
busy_lines=$(count_lines watch.jsonl)
player_running=0
kill -0 "$PLAYER_PID" 2>/dev/null && player_running=1
background_wait "$PLAYER_PID" 20
# From the first all-ok HEALTH the watcher wrote after the check saw every sensor ok.
sed -n "${first_ok_line},${busy_lines}p" watch.jsonl |
  awk '/"class":"HEALTH"/ && !/"state":"(stale|suspect|faulty|invalid)"/ { ok = 1 } ok' >busy.jsonl
not_ok=$(grep -c -E '"state":"(stale|suspect|faulty|invalid)"' busy.jsonl)
busy_ok() { [ "$player_running" = 1 ] && [ -s busy.jsonl ] && [ "$not_ok" = 0 ]; }
check busy_stays_ok "watch lines ${first_ok_line}-${busy_lines} through both steps: $not_ok with a sensor not ok (canplayer still playing: $player_running)" -- busy_ok
grep -E '"state":"(stale|suspect|faulty|invalid)"' busy.jsonl | head -n 2 | cut -c1-400
# The steps themselves moved no node's clock model (the splice of d.log below may: its start
# in the log is where real time had got to before awk cut it, seconds behind under TCG).
rimuctl --socket "$RIMUD_SOCKET" stats --json >stats-busy.json
steps=0
for k in 1 2 3 4 5 6 7; do steps=$((steps + $(json_value stats-busy.json "/nodes/$((k - 1))/clock_steps"))); done
check no_clock_steps "no node clock step counted through both steps ($steps)" -- [ "$steps" = 0 ]

# Silent: the log paused; stale; 2 h back; epochs keep coming (changes only are pushed, so
# the STATS epoch count shows them).
check silent_stale "the bus silent, every sensor stale" -- wait_for 5 all_silent
step_wall_clock -7200 _silent_back
epochs=$(epochs_now)
check silent_epochs_back "epochs go on after the step back (from ${epochs:-?})" -- \
  wait_for 5 stats_at_least /epochs "$((${epochs:-0} + 100))"
# The nodes come back, then go silent again: stale within the latency budget.
segment 4 d.log
play d.log
check back_ok "the nodes back after the step: every sensor ok" -- wait_for 10 all_ok
# The nodes go silent again and the clock steps forward at once (before their last
# epochs are out: 50 ms): stale in time, and no epoch skipped for the 2 h.
background_wait "$PLAYER_PID" 10
ended=$(uptime_s)
step_wall_clock 7200 _silent_forward
wait_for 5 all_silent; silent_rc=$?
stale_s=$(since "$ended")
stale_in_time() { [ "$silent_rc" = 0 ] && awk -v s="$stale_s" 'BEGIN { exit !(s < 2.0) }'; }
check stale_in_time "every sensor stale ${stale_s} s after the log ended (budget 0.05 s, polled every 0.1 s)" -- stale_in_time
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
