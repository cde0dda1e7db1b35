#!/usr/bin/env bash
# Issue 17 item 2, strictly: two rimuds at once on the guest's vcan0, fed by one paced sender
# at 4,004 frames/s (tests/system/daemon/p99-pair-lib.sh), in one QEMU boot: NULL rounds with
# both recording onto tmpfs (the spread of their p99 ratio by chance) and SLOW rounds with one
# recording onto the throttled disk (run-guest.py --slow-disk), alternating which one. Prints
# each round's ratio (slow over tmpfs; B over A for null rounds) and, from the null rounds,
# the ratio bound with 1 % false failures (tests/system/daemon/p99-pair-null.py).
#
#   bash scripts/p99-pair.sh BUILD [NULL_ROUNDS] [SLOW_ROUNDS] [WORK_DIR] [WAITS_ROUNDS]
#
# WAITS_ROUNDS (default 0) are the negative control: as slow rounds, the slow disk's rimud
# rimud-recorder-waits (its io thread waits for every flush's writes and fdatasync). The guest
# runs as system_power_cut's does (--icount GUEST_ICOUNT: guest time counted in instructions,
# so the host's load does not reach the guest's latencies; docs/robustness.md);
# P99_PAIR_GUEST_ARGS replaces those options (`--smp 2`, or empty for plain TCG).
#
# BUILD is a release tree with rimud, rimuctl, rimu-notify-listen, rimu-health-verdict,
# rimu-paced-can-send and system_daemon_data built; RIMUD_GUEST_CACHE as for ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:?BUILD}")
null_rounds=${2:-4}
slow_rounds=${3:-4}
work=${4:-$build/p99-pair}
waits_rounds=${5:-0}
guest_args=${P99_PAIR_GUEST_ARGS-"--icount shift=2,sleep=on,align=off"}
src=tests/system/daemon
data=$build/tests/system/daemon/data
rm -rf "$work"; mkdir -p "$work"
# Null and slow rounds interleaved, so the host's load drifts over both alike.
python3 - "$null_rounds" "$slow_rounds" "$waits_rounds" >"$work/p99-pair-rounds" <<'PY'
import sys
nulls, slows, waits = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
out = []
for i in range(max(nulls, slows, waits)):
    if i < nulls: out.append("null")
    if i < slows: out.append("slow-b" if i % 2 == 0 else "slow-a")
    if i < waits: out.append("waits-a" if i % 2 == 0 else "waits-b")
print("\n".join(out))
PY
rounds=$(grep -c . "$work/p99-pair-rounds")
bash tests/system/system-test.sh --name p99_pair --work-dir "$work" \
  --cache-dir "${RIMUD_GUEST_CACHE:-$build/tests/system/guest-cache}" --steps "$src/p99-pair-steps" \
  --module virtio_pci --module virtio_blk --module ext4 --module crc32c_generic \
  --artifacts "$work/artifacts" --slow-disk 64 --timeout $((120 + 160 * rounds)) --step-timeout $((60 + 160 * rounds)) \
  --bin "$build/daemon/rimud" --bin "$build/tools/rimuctl/rimuctl" \
  --bin "$build/tests/system/daemon/rimu-notify-listen" --bin "$build/tests/system/daemon/rimu-health-verdict" \
  --bin "$build/tests/system/daemon/rimu-paced-can-send" --bin "$build/tests/system/daemon/rimud-recorder-waits" \
  --file "$data/healthy_static_572hz.log" --file "$src/daemon-lib.sh" --file "$src/p99-pair-lib.sh" \
  --file "$src/rimud-vcan.toml" --file "$work/p99-pair-rounds" $guest_args >"$work/system-test.out" 2>&1 || status=$?
grep -h 'RESULT .*:figures\|FAIL' "$work/run/console.log" | sed 's/\r$//' || true
tail -n 1 "$work/system-test.out"
# slow over tmpfs for slow rounds, b over a for null ones
sed -n 's/^RESULT 10-p99-pair:r[0-9]*-\([a-z-]*\):figures PASS .* p99 b\/a \([0-9.]*\)\r\{0,1\}$/\1 \2/p' "$work/run/console.log" >"$work/ratios"
echo "p99-pair: rounds in $work/ratios (pool boots: python3 $src/p99-pair-null.py RATIOS...)"
python3 "$src/p99-pair-null.py" "$work/ratios"
exit "${status:-0}"
