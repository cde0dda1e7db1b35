#!/bin/sh
# Issue 7: four rimu-sim scenarios (healthy, single fault, double fault, dropout) played at
# real time by canplayer into vcan0 (`canplayer -I LOG vcan0=can0`: the logs name can0), a
# fresh rimud each (latched faults are per process, as in a replay). Per scenario:
#   truth      the final health (the last HEALTH a rimuctl watcher got before the log's end
#              made the nodes stale) gives every sensor the truth's state
#   silence    after the log rimud's timer marks the silent nodes stale (the live path)
#   recorded   rimud's recorder holds the frames candump -L saw, in order (less those the
#              kernel counted as dropped from rimud's socket, if any: reported)
# The final HEALTH and the recording go to the host (system_daemon_replay_agreement).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"

run_scenario() {
  name="$1"
  write_rimud_config rimud-vcan.toml "$name.toml" "$name"
  if ! start_rimud "$name.toml" "$name"; then
    rimud_failed_to_start "$name"
    return 1
  fi
  candump -L "$VCAN" >"$name.candump.log" &
  candump_pid=$!; track "$candump_pid"
  if ! wait_for 10 receivers_at_least "$VCAN" 2; then
    fail "$name:listeners" "rimud and candump not both bound to $VCAN after 10 s"
  fi
  if ! start_watch "$name.watch.jsonl"; then
    fail "$name:watch" "no HEALTH from rimuctl watch in 20 s: $(cat "$name.watch.jsonl.err")"
  fi
  t0=$(cut -d' ' -f1 /proc/uptime)
  canplayer -I "$SYSTEM_FILES/$name.log" "$VCAN=can0"; play_rc=$?
  t1=$(cut -d' ' -f1 /proc/uptime)
  check "$name:played" "canplayer played $(count_lines "$SYSTEM_FILES/$name.log") frames in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s (rc=$play_rc)" -- [ "$play_rc" = 0 ]
  check "$name:silence" "after the log every non-faulty sensor goes stale (epoch timer, no frames)" -- wait_for 5 all_silent
  rimuctl --socket "$RIMUD_SOCKET" stats --json >"$name.stats.json"
  drops=$(json_value "$name.stats.json" /drops/kernel)
  cpu_s=$(rimud_cpu_s)
  stop_watch
  stop_rimud; rc=$?
  check "$name:exit" "rimud exited $rc on SIGTERM" -- [ "$rc" = 0 ]
  kill -TERM "$candump_pid"; wait "$candump_pid"

  if rimu-health-verdict before-silence "$name.watch.jsonl" >"$name.final.json" 2>"$name.final.err"; then
    verdict "$name:truth" truth "$SYSTEM_FILES/$name.truth.json" "$name.final.json"
    keep_artifact "$name.final.json"
  else
    fail "$name:truth" "no final HEALTH: $(cat "$name.final.err")"
  fi
  compare_recorded "$name:recorded" "$name.candump.log" "$name.frames.log" "$drops"
  check "$name:no_kernel_drops" "kernel drops on rimud's socket: ${drops:-?} (rimud used $cpu_s s of CPU)" -- [ "$drops" = 0 ]
  keep_artifact "$name.frames.log"
  keep_artifact "$name.stats.json"
  keep_artifact "rimud-$name.err" "$name.rimud.err"
  echo "  $name: $(grep -c . "$name.watch.jsonl") objects watched; rimud CPU $cpu_s s; $(grep -o '"kernel":[0-9]*' "$name.stats.json" | head -n 1)"
}

for scenario in healthy_static bias_single double_78_same_sign dropout_temporary; do
  run_scenario "$scenario"
done
