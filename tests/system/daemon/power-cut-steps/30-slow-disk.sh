#!/bin/sh
# Issue 17: the loop never waits on the disk. rimud records 4,004 frames a second (a
# healthy scenario of 7 nodes at 572 Hz, healthy_static_572hz.log, sample_rate_hz = 572,
# epochs at 100 Hz) three times: onto a fast disk (tmpfs), onto $SYSTEM_SLOW_DISK, an ext4
# disk QEMU throttles to 25 requests/s and 2 MB/s (run-guest.py --slow-disk: every fdatasync
# 100-600 ms), and onto tmpfs again. rimu-paced-can-send puts the log on vcan0 at its rate, a
# 1 ms slot's frames per wake-up (canplayer and cangen wake once per frame, and under TCG
# manage ~150 frames/s). In every run rimud receives every frame sent, the kernel drops
# nothing for it (STATS drops.kernel), the recorder drops nothing; on the slow disk the
# epochs' latency p99 (receipt_to_push, the same log's epochs) stays within twice the slower
# tmpfs run's + 5 ms.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_572hz.log"
log_frames=$(count_lines "$log")

mkdir -p /mnt/fast /mnt/slow
mount -t tmpfs tmpfs /mnt/fast
if ! out="$(mount -t ext4 "$SYSTEM_SLOW_DISK" /mnt/slow 2>&1)"; then
  fail mount "mount -t ext4 $SYSTEM_SLOW_DISK /mnt/slow: $out"
  exit 1
fi

# `record_at_4khz TAG DIR`: one run; leaves TAG.stats.json (STATS once rimud has received
# what was sent) and TAG.sent (the sender's summary line).
record_at_4khz() {
  write_rimud_config rimud-vcan.toml "rimud-$1.toml"
  sed -i 's/^sample_rate_hz = 100.0$/sample_rate_hz = 572.0/' "rimud-$1.toml"
  grep -q '^sample_rate_hz = 572.0$' "rimud-$1.toml" || { fail "$1:config" "no sample_rate_hz = 100.0 in rimud-vcan.toml to raise"; return 1; }
  # Epochs at 100 Hz, the frames at 4 kHz: at 572 Hz epochs the emulated CPU ran near
  # saturation and late epochs fed more work (docs/performance.md), which swamped the disk's.
  printf '\n[alignment]\nepoch_rate_hz = 100.0\n' >>"rimud-$1.toml"
  printf '\n[recorder]\nenabled = true\nframes_path = "%s"\njournal_path = "%s"\nflush_interval_ms = 1000\n' \
    "$2/frames.log" "$2/health.jsonl" >>"rimud-$1.toml"
  if ! start_rimud "rimud-$1.toml" "$1"; then
    rimud_failed_to_start "$1"
    return 1
  fi
  wait_for 10 receivers_at_least "$VCAN" 1 || fail "$1:listener" "rimud not on $VCAN"
  _cpu_before=$(head -n 1 /proc/stat)
  rimu-paced-can-send "$VCAN" "$log" >"$1.sent" 2>"$1.sent.err" &
  _sender=$!; track "$_sender"
  if ! background_wait "$_sender" 30; then
    fail "$1:sender" "rimu-paced-can-send: $(cat "$1.sent" "$1.sent.err" | tr '\n' ' ')"
    return 1
  fi
  # The emulated CPU's idle share (idle + iowait) while sending: near 0 % means latency measures the emulator.
  printf '%s\n%s\n' "$_cpu_before" "$(head -n 1 /proc/stat)" |
    awk 'NR == 1 { for (i = 2; i <= NF; i++) a[i] = $i } NR == 2 { for (i = 2; i <= NF; i++) t += $i - a[i]; printf "%.0f\n", 100 * ($5 + $6 - a[5] - a[6]) / t }' >"$1.idle"
  _sent=$(awk '$1 == "sent" { print $2 }' "$1.sent")
  # rimud may still be reading what the kernel queued for it; 20 s is far beyond that.
  wait_for 20 stats_at_least /sources/0/received "$_sent" || true
  rimuctl --socket "$RIMUD_SOCKET" --timeout 5 stats --json >"$1.stats.json" 2>"$1.stats.err"
  stop_rimud
  keep_artifact "$1.stats.json"
  keep_artifact "$1.sent"
}

# tmpfs before and after the slow disk: the later of two runs was the slower in either order
# (p99 29 ms then 101 ms fast/slow; 11 ms then 18 ms slow/fast), whatever the disk.
mkdir -p /mnt/fast/before /mnt/fast/after
record_at_4khz fast /mnt/fast/before || exit 1
record_at_4khz slow /mnt/slow || exit 1
record_at_4khz after /mnt/fast/after || exit 1

for tag in fast slow after; do
  eval "${tag}_sent=\$(awk '\$1 == \"sent\" { print \$2 }' $tag.sent)"
  eval "${tag}_rate=\$(awk '\$1 == \"sent\" { print \$12 }' $tag.sent)"
  eval "${tag}_idle=\$(cat $tag.idle)"
  eval "${tag}_drops=\$(json_value $tag.stats.json /drops/kernel)"
  eval "${tag}_p99=\$(json_value $tag.stats.json /latency/receipt_to_push/p99_us)"
  eval "${tag}_p50=\$(json_value $tag.stats.json /latency/receipt_to_push/p50_us)"
  eval "${tag}_epochs=\$(json_value $tag.stats.json /epochs)"
  eval "${tag}_changes=\$(json_value $tag.stats.json /health_changes)"
  eval "${tag}_received=\$(json_value $tag.stats.json /sources/0/received)"
  eval "${tag}_recorded=\$(json_value $tag.stats.json /recorder/frames)"
  eval "${tag}_lost=\$(json_value $tag.stats.json /recorder/frames_dropped)"
  eval "${tag}_sync_max=\$(json_value $tag.stats.json /recorder/queue/sync_max_ms)"
  eval "${tag}_high=\$(json_value $tag.stats.json /recorder/queue/queued_high_water)"
done
pass figures "fast disk: sent $fast_sent at ${fast_rate}/s, received $fast_received, drops.kernel $fast_drops, $fast_epochs epochs, receipt_to_push p50 ${fast_p50} us p99 ${fast_p99} us, $fast_changes health changes, guest CPU idle ${fast_idle} %, slowest sync ${fast_sync_max} ms; slow disk: sent $slow_sent at ${slow_rate}/s, received $slow_received, drops.kernel $slow_drops, $slow_epochs epochs, p50 ${slow_p50} us p99 ${slow_p99} us, $slow_changes health changes, guest CPU idle ${slow_idle} %, slowest sync ${slow_sync_max} ms, queue high water $slow_high batches; fast disk after: sent $after_sent at ${after_rate}/s, received $after_received, drops.kernel $after_drops, $after_epochs epochs, p50 ${after_p50} us p99 ${after_p99} us, $after_changes health changes, guest CPU idle ${after_idle} %; sender: $(cat fast.sent) / $(cat slow.sent) / $(cat after.sent)"
check slow_disk_is_slow "the slow disk's slowest sync ${slow_sync_max} ms (fast: ${fast_sync_max} ms)" -- \
  awk -v s="$slow_sync_max" 'BEGIN { exit !(s >= 50) }'
recorded_all() { [ "$1" = "$2" ] && [ "$3" = 0 ]; }
for tag in fast slow after; do
  eval "sent=\$${tag}_sent rate=\$${tag}_rate received=\$${tag}_received drops=\$${tag}_drops recorded=\$${tag}_recorded lost=\$${tag}_lost"
  check "$tag:sent_at_4khz" "sent $sent of the log's $log_frames frames at $rate frames/s (at least 3,900: the log's 4,004 less 2.5 %)" -- \
    awk -v n="$sent" -v all="$log_frames" -v r="$rate" 'BEGIN { exit !(n == all && r >= 3900) }'
  check "$tag:received_all" "rimud received $received of $sent frames sent" -- [ "$received" = "$sent" ]
  check "$tag:no_kernel_drops" "STATS drops.kernel: $drops" -- [ "$drops" = 0 ]
  check "$tag:nothing_dropped_by_the_recorder" "recorder: $recorded of $sent frames written, $lost dropped" -- \
    recorded_all "$recorded" "$sent" "$lost"
done
# Unchanged: on the same log's epochs, the slow disk's p99 within twice the p99 of the slower
# tmpfs run + 5 ms (the latency histogram's buckets are 1/16 of a power of two apart), or
# within that p99 + half the slowest sync, whichever is larger. A loop that waited for the
# disk would hold every epoch due during a sync (100-600 ms, one a second: 10-60 % of the
# epochs at 100 Hz) for up to the sync's length, so its p99 would pass the second bound too;
# the first alone fails on an emulated CPU the guest kernel's ext4 work starves (load 3 and
# more on the host). Always judged.
p99_within() {
  awk -v a="$1" -v b="$2" -v s="$3" -v sync_ms="$4" 'BEGIN {
    if (a !~ /^[0-9.]+$/ || b !~ /^[0-9.]+$/ || s !~ /^[0-9.]+$/ || sync_ms !~ /^[0-9.]+$/) exit 1
    t = a + 0 > b + 0 ? a + 0 : b + 0
    bound = 2 * t + 5000; if (t + 500 * sync_ms > bound) bound = t + 500 * sync_ms
    exit !(s + 0 <= bound) }'
}
# The same as ratios, for p99-null-ratio.py: tmpfs against tmpfs in this boot is the p99's
# spread by chance (docs/performance.md: at a shared host's load it allows no tighter bound).
p99_ratios() {
  awk -v a="$1" -v b="$2" -v s="$3" 'BEGIN {
    if (a !~ /^[0-9.]+$/ || b !~ /^[0-9.]+$/ || s !~ /^[0-9.]+$/ || a + 0 == 0 || b + 0 == 0) { print "?"; exit }
    t = a + 0 > b + 0 ? a + 0 : b + 0; u = a + 0 > b + 0 ? b + 0 : a + 0
    printf "tmpfs/tmpfs %.2f, slow/larger tmpfs %.2f (p99-null-ratio.py %s:%s)", t / u, s / t, a, b }'
}
pass p99_ratios "$(p99_ratios "$fast_p99" "$after_p99" "$slow_p99")"
check p99_unchanged "epoch latency p99 ${slow_p99} us on the slow disk, ${fast_p99} us and ${after_p99} us on tmpfs before and after it (at most twice the larger + 5 ms, or the larger + half the slowest sync, ${slow_sync_max} ms)" -- \
  p99_within "$fast_p99" "$after_p99" "$slow_p99" "$slow_sync_max"
