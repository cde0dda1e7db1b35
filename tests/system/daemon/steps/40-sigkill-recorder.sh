#!/bin/sh
# Issue 7: rimud killed with SIGKILL in the middle of a run, its recorder on (written out
# every 500 ms). What it left must be a valid candump log: every line parses (canplayer's
# parser, which stops at the first bad line, and rimud's own reader), its frames are the
# first frames candump -L saw, and it misses at most the last second before the kill (a
# marker frame sent just before the kill dates it).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_10s.log"

write_rimud_config rimud-vcan.toml rimud.toml run 500
if ! start_rimud rimud.toml kill; then
  rimud_failed_to_start kill
  exit 1
fi
candump -L "$VCAN" >candump.log &
candump_pid=$!; track "$candump_pid"
wait_for 10 receivers_at_least "$VCAN" 2 || fail listeners "rimud and candump not both on $VCAN"
canplayer -I "$log" "$VCAN=can0" &
player_pid=$!; track "$player_pid"
sleep 4
cansend "$VCAN" 7FF#4B494C4C
kill -KILL "$RIMUD_PID"
wait "$RIMUD_PID"; rc=$?
check killed "rimud ended by SIGKILL (rc=$rc)" -- [ "$rc" = 137 ]
sleep 1
kill "$player_pid" 2>/dev/null; wait "$player_pid" 2>/dev/null
kill -TERM "$candump_pid"; wait "$candump_pid"

recorded=$(count_lines run.frames.log)
check recorded_something "the recorder wrote $recorded lines before the kill" -- [ "$recorded" -gt 0 ]
# canplayer refuses the whole file at its first malformed line ("incorrect line format").
# -t: no pacing; the frames go back onto vcan0, where nobody listens any more.
canplayer -t -I run.frames.log "$VCAN=vcan0" >canplayer.out 2>&1; parse_rc=$?
check parses_canplayer "canplayer read all $recorded lines (rc=$parse_rc $(head -c 80 canplayer.out))" -- [ "$parse_rc" = 0 ]
rimud --replay run.frames.log --speed max --config "$SYSTEM_FILES/rimud-vcan.toml" >replay.jsonl 2>replay.err
summary=$(grep 'replayed' replay.err)
check parses_rimud "rimud's reader: $summary" -- grep -q " $recorded frames, .* 0 malformed lines" replay.err

frames_of run.frames.log >recorded.frames
frames_of candump.log | head -n "$recorded" >candump-prefix.frames
compare_lines prefix_of_candump candump-prefix.frames recorded.frames "frames (the recording against candump's first $recorded)"

marker=$(awk '$3 == "7FF#4B494C4C" { print substr($1, 2, length($1) - 2); exit }' candump.log)
last=$(awk 'END { print substr($1, 2, length($1) - 2) }' run.frames.log)
lost=$(awk -v m="$marker" '$3 != "7FF#4B494C4C" && substr($1, 2, length($1) - 2) + 0 <= m + 0 { n++ } END { print n + 0 }' candump.log)
lost=$((lost - recorded))
gap=$(awk -v a="$last" -v b="$marker" 'BEGIN { printf "%.3f", b - a }')
# The kill follows the marker, and the player goes on meanwhile: a rimud that the loaded guest
# lets run between the two records a few frames after the marker (gap -0.001 s, -2 frames, seen
# at host load 13-16). More than 0.1 s after it would be frames the kill did not stop.
within() { awk -v g="$gap" 'BEGIN { exit !(g >= -0.1 && g <= 1.0) }'; }
check loses_at_most_1s "last recorded frame ${gap} s before the kill ($lost frames candump saw were not yet written out)" -- within
