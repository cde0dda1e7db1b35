#!/usr/bin/env bash
# Issue 17 item 2, strictly: two rimuds at once on the guest's vcan0, fed by one paced sender
# at 4,004 frames/s (tests/system/daemon/p99-pair-lib.sh), in one QEMU boot: NULL rounds with
# both recording onto tmpfs (the spread of their p99 ratio by chance) and SLOW rounds with one
# recording onto the throttled disk (run-guest.py --slow-disk), alternating which one. Prints
# each round's ratio (slow over tmpfs; B over A for null rounds) and, from the null rounds,
# the ratio bound with 1 % false failures (tests/system/daemon/p99-pair-null.py).
#
#   bash scripts/p99-pair.sh BUILD [NULL_ROUNDS] [SLOW_ROUNDS] [WORK_DIR]
#
# BUILD is a release tree with rimud, rimuctl, rimu-notify-listen, rimu-health-verdict,
# rimu-paced-can-send and system_daemon_data built; RIMUD_GUEST_CACHE as for ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:?BUILD}")
null_rounds=${2:-4}
slow_rounds=${3:-4}
work=${4:-$build/p99-pair}
src=tests/system/daemon
data=$build/tests/system/daemon/data
rm -rf "$work"; mkdir -p "$work"
# Null and slow rounds interleaved, so the host's load drifts over both alike.
python3 - "$null_rounds" "$slow_rounds" >"$work/p99-pair-rounds" <<'PY'
import sys
nulls, slows = int(sys.argv[1]), int(sys.argv[2])
out, s = [], 0
for i in range(max(nulls, slows)):
    if i < nulls: out.append("null")
    if i < slows: out.append("slow-b" if s % 2 == 0 else "slow-a"); s += 1
print("\n".join(out))
PY
rounds=$(grep -c . "$work/p99-pair-rounds")
bash tests/system/system-test.sh --name p99_pair --work-dir "$work" \
  --cache-dir "${RIMUD_GUEST_CACHE:-$build/tests/system/guest-cache}" --steps "$src/p99-pair-steps" \
  --module virtio_pci --module virtio_blk --module ext4 --module crc32c_generic \
  --artifacts "$work/artifacts" --slow-disk 64 --timeout $((120 + 160 * rounds)) --step-timeout $((60 + 160 * rounds)) \
  --bin "$build/daemon/rimud" --bin "$build/tools/rimuctl/rimuctl" \
  --bin "$build/tests/system/daemon/rimu-notify-listen" --bin "$build/tests/system/daemon/rimu-health-verdict" \
  --bin "$build/tests/system/daemon/rimu-paced-can-send" \
  --file "$data/healthy_static_572hz.log" --file "$src/daemon-lib.sh" --file "$src/p99-pair-lib.sh" \
  --file "$src/rimud-vcan.toml" --file "$work/p99-pair-rounds" >"$work/system-test.out" 2>&1 || status=$?
grep -h 'RESULT .*:figures\|FAIL' "$work/run/console.log" | sed 's/\r$//' || true
tail -n 1 "$work/system-test.out"
# slow over tmpfs for slow rounds, b over a for null ones
sed -n 's/^RESULT 10-p99-pair:r[0-9]*-\([a-z-]*\):figures PASS .* p99 b\/a \([0-9.]*\)\r\{0,1\}$/\1 \2/p' "$work/run/console.log" >"$work/ratios"
echo "p99-pair: rounds in $work/ratios (pool boots: python3 $src/p99-pair-null.py RATIOS...)"
python3 "$src/p99-pair-null.py" "$work/ratios"
exit "${status:-0}"
