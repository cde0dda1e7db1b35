#!/bin/sh
# Issue 17, boot 2, after the power cut of step 10: the disk mounts (ext4 replays its
# journal), the recording is its rotated files and the newest, oldest first, and
# - it replays: rimud --replay reads every line but at most a last one cut short;
# - no frame is lost or doubled across the rotations: its frames are the first frames of the
#   played log, in order;
# - at most the flush interval (1 s) + 1 s of frames before the marker (the power cut's
#   note: step 10 sent it just before the cut) is missing.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_15s.log"
disk=/mnt/blackbox
marker="$SYSTEM_BOOT_NOTE"
flush_s=1

check second_boot "boot $SYSTEM_BOOT, the power cut's note: marker at $marker" -- [ "$SYSTEM_BOOT" = 2 -a -n "$marker" ]
mkdir -p "$disk"
if ! out="$(mount -t ext4 "$SYSTEM_DISK" "$disk" 2>&1)"; then
  fail mount "mount -t ext4 $SYSTEM_DISK $disk after the cut: $out"
  exit 1
fi
pass mount "$SYSTEM_DISK mounted after the cut: $(dmesg | grep -m1 -o 'EXT4-fs ([^)]*): recovery complete' || echo 'no journal recovery needed')"

# frames.log.N (oldest) ... frames.log.1, frames.log.
rotated=$(ls "$disk" | sed -n 's/^frames\.log\.\([0-9][0-9]*\)$/\1/p' | sort -rn)
: >recorded.log
files=""
for n in $rotated; do
  cat "$disk/frames.log.$n" >>recorded.log
  files="$files frames.log.$n($(count_lines "$disk/frames.log.$n"))"
done
[ -f "$disk/frames.log" ] && cat "$disk/frames.log" >>recorded.log
files="$files frames.log($(count_lines "$disk/frames.log"))"
for f in "$disk"/frames.log* "$disk/health.jsonl"; do [ -f "$f" ] && keep_artifact "$f"; done
check rotated "the recording rotated across the run:$files" -- [ -n "$rotated" ]

# Every whole line replays; the only line rimud may refuse is a last one cut short.
rimud --replay recorded.log --speed max --config "$SYSTEM_FILES/rimud-vcan.toml" >replay.jsonl 2>replay.err
replay_rc=$?
summary=$(grep 'replayed' replay.err)
malformed=$(echo "$summary" | sed -n 's/.* \([0-9][0-9]*\) malformed lines.*/\1/p')
cut_ok() {
  [ "$replay_rc" = 0 ] || return 1
  [ "$malformed" = 0 ] && return 0
  [ "$malformed" = 1 ] && grep -q 'the last line has no newline' replay.err
}
check replays "rimud --replay (rc=$replay_rc): $summary $(grep -o 'recorded.log:[0-9]*: the last line has no newline' replay.err)" -- cut_ok

# The recording is the played log's beginning, frame for frame (the marker left out).
frames_of recorded.log | grep -v '^7FF#' >recorded.frames
recorded=$(count_lines recorded.frames)
frames_of "$log" | head -n "$recorded" >played-prefix.frames
compare_lines prefix_of_played played-prefix.frames recorded.frames "frames (the recording against the played log's first $recorded)"

# What is missing: the log's frames played before the marker that the disk does not hold.
first=$(awk '$3 !~ /^7FF#/ { print substr($1, 2, length($1) - 2); exit }' recorded.log)
last=$(awk '/^\(/ && $3 !~ /^7FF#/ { t = substr($1, 2, length($1) - 2) } END { print t }' recorded.log)
log_first=$(awk '{ print substr($1, 2, length($1) - 2); exit }' "$log")
played=$(awk -v f="$log_first" -v a="$first" -v m="$marker" \
  '{ if (substr($1, 2, length($1) - 2) - f <= m - a) n++ } END { print n + 0 }' "$log")
kept=$(awk -v m="$marker" '/^\(/ && $3 !~ /^7FF#/ && substr($1, 2, length($1) - 2) + 0 <= m + 0 { n++ } END { print n + 0 }' recorded.log)
missing=$((played - kept)); [ "$missing" -lt 0 ] && missing=0
gap=$(awk -v a="$last" -v b="$marker" 'BEGIN { printf "%.3f", b - a }')
within() { awk -v g="$gap" -v limit="$flush_s" 'BEGIN { exit !(g <= limit + 1.0) }'; }
check loses_at_most_flush_plus_1s \
  "last frame on the disk ${gap} s before the marker (negative: after it; flush interval ${flush_s} s); $missing of the $played frames played before the marker missing, $((recorded - kept)) frames from after it kept too" -- within

# The health journal survives the same way: every whole line replays. (Empty when no health
# change came in time for a sync before the cut: a guest slowed down by a loaded host can
# take seconds to its first epoch.)
if [ -s "$disk/health.jsonl" ]; then
  rimud --replay "$disk/health.jsonl" >journal.jsonl 2>journal.err
  jsummary=$(grep 'replayed journal' journal.err)
  jmalformed=$(echo "$jsummary" | sed -n 's/.* \([0-9][0-9]*\) malformed lines.*/\1/p')
  check journal_replays "$jsummary" -- [ -n "$jmalformed" -a "${jmalformed:-9}" -le 1 ]
else
  pass journal_replays "the journal is empty: no health change was synced before the cut"
fi
