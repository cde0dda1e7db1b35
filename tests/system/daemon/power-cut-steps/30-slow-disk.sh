#!/bin/sh
# Issue 17: the loop never waits on the disk. rimud records about 4,000 frames a second
# (a healthy 10 s log at 700 frames/s, with cangen filling the bus with 3,300/s more) twice:
# onto a fast disk (tmpfs), then onto $SYSTEM_SLOW_DISK, an ext4 disk QEMU throttles to 25
# requests/s and 2 MB/s (run-guest.py --slow-disk: every fdatasync a few hundred ms). On the
# slow disk the kernel drops nothing for rimud (STATS drops.kernel), the recorder drops
# nothing, and the epochs' latency p99 (receipt_to_push) is that of the fast run.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_10s.log"
filler_gap_ms=0.3

mkdir -p /mnt/fast /mnt/slow
mount -t tmpfs tmpfs /mnt/fast
if ! out="$(mount -t ext4 "$SYSTEM_SLOW_DISK" /mnt/slow 2>&1)"; then
  fail mount "mount -t ext4 $SYSTEM_SLOW_DISK /mnt/slow: $out"
  exit 1
fi

# `record_at_4khz TAG DIR`: one run; leaves TAG.stats.json (STATS at the end of the log).
record_at_4khz() {
  write_rimud_config rimud-vcan.toml "rimud-$1.toml"
  printf '\n[recorder]\nenabled = true\nframes_path = "%s"\njournal_path = "%s"\nflush_interval_ms = 1000\n' \
    "$2/frames.log" "$2/health.jsonl" >>"rimud-$1.toml"
  if ! start_rimud "rimud-$1.toml" "$1"; then
    rimud_failed_to_start "$1"
    return 1
  fi
  wait_for 10 receivers_at_least "$VCAN" 1 || fail "$1:listener" "rimud not on $VCAN"
  canplayer -I "$log" "$VCAN=can0" &
  _player=$!; track "$_player"
  # 0.3 ms apart, ~3,300 frames/s asked for, on an ID no node uses (the router counts and
  # ignores them); what the emulated CPU achieves is in the figures (received / 10 s): under
  # TCG cangen manages ~150/s, the same with 1 ms gaps.
  cangen "$VCAN" -g "$filler_gap_ms" -I 7A0 -L 8 -D i &
  _filler=$!; track "$_filler"
  background_wait "$_player" 30
  kill "$_filler" 2>/dev/null; wait "$_filler" 2>/dev/null
  sleep 1
  rimuctl --socket "$RIMUD_SOCKET" --timeout 5 stats --json >"$1.stats.json" 2>"$1.stats.err"
  stop_rimud
  keep_artifact "$1.stats.json"
}

record_at_4khz fast /mnt/fast || exit 1
record_at_4khz slow /mnt/slow || exit 1

for tag in fast slow; do
  eval "${tag}_drops=\$(json_value $tag.stats.json /drops/kernel)"
  eval "${tag}_p99=\$(json_value $tag.stats.json /latency/receipt_to_push/p99_us)"
  eval "${tag}_received=\$(json_value $tag.stats.json /sources/0/received)"
  eval "${tag}_recorded=\$(json_value $tag.stats.json /recorder/frames)"
  eval "${tag}_lost=\$(json_value $tag.stats.json /recorder/frames_dropped)"
  eval "${tag}_sync_max=\$(json_value $tag.stats.json /recorder/queue/sync_max_ms)"
  eval "${tag}_high=\$(json_value $tag.stats.json /recorder/queue/queued_high_water)"
done
rate=$(awk -v n="$slow_received" 'BEGIN { printf "%.0f", n / 10 }')
pass figures "fast disk: $fast_received frames, p99 ${fast_p99} us, drops.kernel $fast_drops, slowest sync ${fast_sync_max} ms; slow disk: $slow_received frames (~$rate/s), p99 ${slow_p99} us, drops.kernel $slow_drops, slowest sync ${slow_sync_max} ms, queue high water $slow_high batches"
check slow_disk_is_slow "the slow disk's slowest sync ${slow_sync_max} ms (fast: ${fast_sync_max} ms)" -- \
  awk -v s="$slow_sync_max" 'BEGIN { exit !(s >= 50) }'
check no_kernel_drops "STATS drops.kernel on the slow disk: $slow_drops" -- [ "$slow_drops" = 0 ]
check nothing_dropped_by_the_recorder "recorder: $slow_recorded frames written, $slow_lost dropped" -- [ "$slow_lost" = 0 ]
# Unchanged: at most twice the fast run's + 5 ms; a loop that waited for the disk would add
# the syncs' hundreds of ms. Judged only when the fast run kept up (p99 under 100 ms): on a
# loaded host the emulated CPU falls seconds behind on tmpfs as well, and the latency then
# measures the emulator. Not judged is said on the console, and is no pass.
same_p99() { awk -v f="$fast_p99" -v s="$slow_p99" 'BEGIN { exit !(s <= 2 * f + 5000) }'; }
if awk -v f="$fast_p99" 'BEGIN { exit !(f < 100000) }'; then
  check p99_unchanged "epoch latency p99 ${slow_p99} us on the slow disk, ${fast_p99} us on the fast one" -- same_p99
else
  echo "NOTE 30-slow-disk: p99 not judged: the fast run's p99 was ${fast_p99} us (the emulated CPU did not keep up); slow ${slow_p99} us"
fi
