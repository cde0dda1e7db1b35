#!/bin/sh
# Issue 17 item 2: the loop never waits on the disk. Two rimuds at once on vcan0, fed by one
# rimu-paced-can-send with a healthy scenario of 7 nodes at 572 Hz (healthy_static_572hz.log:
# 4,004 frames/s; sample_rate_hz = 572, epochs at 100 Hz), each recording into its own
# directory (p99-pair-lib.sh). Both see the same frames and every stall of the guest's CPU, so
# the ratio of their epoch latency p99 (STATS receipt_to_push) measures what differs: the
# disk. Rounds, in order:
#   null     both onto tmpfs: their p99 ratio within the null distribution's bounds;
#   slow-b   rimud b onto $SYSTEM_SLOW_DISK, an ext4 disk QEMU throttles to 8 requests/s and
#            2 MB/s (run-guest.py --slow-disk: the slowest fdatasync 160-320 ms of the guest's
#            time; at least 20 ms is checked, tmpfs takes under 1 ms): b's p99 over a's
#            within the bound (p99 unchanged);
#   waits-a  the negative control: rimud-recorder-waits (its io thread waits for every
#            flush's writes and fdatasync, as before issue 17) onto the slow disk: over the
#            bound, or the bound would not catch a loop that waits on the disk.
# In the null and slow rounds both rimuds receive every frame sent at >= 3,900 frames/s, the
# kernel drops nothing for them, their recorders drop nothing.
#
# The guest runs under -icount (system_power_cut in tests/system/daemon/CMakeLists.txt): its
# clock counts the instructions it executes, so a host that takes QEMU's CPU away (CI's other
# tests, other guests) stretches the run's wall time, not the guest's latencies; without it
# the guest saturated and p99 reached seconds on tmpfs too (docs/robustness.md).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
. "$SYSTEM_FILES/p99-pair-lib.sh"

# The bounds at 0.1 % false failures each (one-sided prediction bounds of one more null round
# from the pooled null rounds, Student's t):
#   python3 tests/system/daemon/p99-pair-null.py --false-failure 0.001 tests/system/daemon/p99-pair-rounds/*.ratios
# P99_BOUND_B on B/A when b is on the slow disk, P99_BOUND_A on A/B when a is.
P99_BOUND_A=2.04
P99_BOUND_B=1.83
ROUNDS="null slow-b waits-a"

mkdir -p /mnt/fast /mnt/slow
mount -t tmpfs tmpfs /mnt/fast
if ! out="$(mount -t ext4 "$SYSTEM_SLOW_DISK" /mnt/slow 2>&1)"; then
  fail mount "mount -t ext4 $SYSTEM_SLOW_DISK /mnt/slow: $out"
  exit 1
fi
n=0
for kind in $ROUNDS; do
  n=$((n + 1))
  pair_kind_round "$n" "$kind" || continue
  case "$kind" in waits-*) ;; *) pair_checks "$PAIR_TAG" ;; esac
  case "$kind" in
    slow-*)
      _slow=$(json_value "$PAIR_TAG.${kind#slow-}.stats.json" /recorder/queue/sync_max_ms)
      check "$PAIR_TAG:slow_disk_is_slow" "the slow disk's slowest sync ${_slow} ms" -- \
        awk -v s="$_slow" 'BEGIN { exit !(s >= 20) }' ;;
  esac
  pair_judge "$PAIR_TAG" "$kind" "$P99_BOUND_A" "$P99_BOUND_B"
done
