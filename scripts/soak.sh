#!/usr/bin/env bash
# The soak run (issue 8): a long flight with random faults injected, replayed at --speed max
# through the real rimud built with ASan + UBSan. Passes when rimud exits 0, the sanitizers
# report nothing, and memory stays flat (the largest RSS of the second half of the run is
# within 10 % + 4 MiB of the largest of the first half). Prints the figures docs/robustness.md
# quotes ("Soak run").
#
#   bash scripts/soak.sh SIM_BUILD SANITIZED_BUILD [DURATION_S] [RATE_HZ] [SEED]
#
# SIM_BUILD holds tools/sim/rimu-sim (any build; release is quicker), SANITIZED_BUILD
# daemon/rimud built with -DRIMUD_SANITIZE=ON (scripts/build.sh sanitize: build-sanitize).
# Defaults: 3600 s at 100 Hz, seed 1. The log (about 115 MB at 100 Hz) goes to a temporary
# directory, removed afterwards; SOAK_KEEP=DIR keeps the scenario, the truth, rimud's health
# lines and stderr and the RSS samples there.
set -euo pipefail
cd "$(dirname "$0")/.."
sim=${1:?SIM_BUILD}/tools/sim/rimu-sim
rimud=${2:?SANITIZED_BUILD}/daemon/rimud
duration=${3:-3600}
rate=${4:-100}
seed=${5:-1}
for b in "$sim" "$rimud"; do [[ -x $b ]] || { echo "soak.sh: $b not built" >&2; exit 2; }; done
[[ $(nm "$rimud" 2>/dev/null | grep -c __asan_init) != 0 ]] || { echo "soak.sh: $rimud is not built with ASan" >&2; exit 2; }
work=$(mktemp -d /tmp/rimud-soak.XXXXXX)
keep() {
  if [[ -n ${SOAK_KEEP:-} ]]; then
    mkdir -p "$SOAK_KEEP"
    cp "$work"/soak.toml "$work"/truth.json "$work"/health.jsonl "$work"/stderr "$work"/rss "$SOAK_KEEP"/ 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap keep EXIT

# The faults, drawn from the seed: every node reboots once; one temporary fault a minute of
# the kinds FDI must not blame (dropouts, INT32_MIN, self-test and over-temperature flags) on
# random nodes; two that it must isolate (a bias at 2/3 of the flight, a ramp at 5/6, on two
# other nodes); bus events (warning, passive, bus-off for up to 1 s, overflows) and a busy,
# lossy bus throughout. Passing also needs the end state to be the expected one: exactly the
# biased and the ramped node faulty.
python3 - "$duration" "$rate" "$seed" > "$work/soak.toml" <<'PY'
import random, sys
duration, rate, seed = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
rng = random.Random(seed)
out = [f"[scenario]\nduration_s = {duration}\nrate_hz = {rate}\nseed = {seed}\nname = \"soak\"",
       "[bus]\nlatency_min_ms = 0.1\nlatency_max_ms = 4.0\ntail_probability = 0.002\ntail_max_ms = 30.0\n"
       "drop_rate = 0.0005",
       "[bus.background]\nstandard_hz = 20.0\nextended_hz = 5.0\nremote_hz = 1.0\nfd_hz = 2.0\nwrong_length_hz = 1.0"]
for node in range(1, 8):
    counter = '\nreboot_counter = "restarts"' if rng.random() < 0.5 else ""
    out.append(f"[[clocks.node]]\nnode = {node}\nreboot_at_s = {rng.uniform(60, duration - 60):.3f}\n"
               f"reboot_gap_s = {rng.uniform(0.01, 0.1):.3f}{counter}")
kinds = ["dropout", "no_measurement", "self_test", "over_temperature"]
faults = duration // 60
for i in range(faults):
    kind = rng.choice(kinds)
    onset = 10 + i * (duration - 130) / faults + rng.uniform(0, 30)
    out.append(f"[[fault]]\nnode = {rng.randint(1, 7)}\nkind = \"{kind}\"\nonset_s = {onset:.3f}\n"
               f"end_s = {onset + rng.uniform(1, 20):.3f}")
biased, ramped = rng.sample(range(1, 8), 2)
out.append(f"[[fault]]\nnode = {biased}\nkind = \"bias\"\nonset_s = {duration * 2 / 3:.1f}\nmagnitude_mps2 = 0.3")
out.append(f"[[fault]]\nnode = {ramped}\nkind = \"ramp\"\nonset_s = {duration * 5 / 6:.1f}\n"
           "rate_mps2_per_s = 0.01")
# For the check at the end: the nodes that must end faulty, and only they.
out.append(f"[expected]\nstates = {[('faulty' if k in (biased, ramped) else 'ok') for k in range(1, 8)]}".replace("'", '"'))
for i in range(duration // 120):
    kind = rng.choice(["error_warning", "error_passive", "error_active", "rx_overflow", "bus_error"])
    out.append(f"[[bus.event]]\nat_s = {rng.uniform(5, duration - 5):.3f}\nkind = \"{kind}\"")
for i in range(duration // 900 + 1):
    # rimu-sim sends the restart after off_for_s.
    out.append(f"[[bus.event]]\nat_s = {rng.uniform(30, duration - 30):.3f}\nkind = \"bus_off\"\n"
               f"off_for_s = {rng.uniform(0.1, 1.0):.2f}")
print("\n\n".join(out))
PY

"$sim" "$work/soak.toml" -o "$work/soak.log" --truth "$work/truth.json" >/dev/null
frames=$(wc -l < "$work/soak.log")
echo "soak: $duration s at $rate Hz, 7 nodes, seed $seed: $frames log lines" \
     "($(grep -c '^\[\[fault\]\]' "$work/soak.toml") faults, $(grep -c '^\[\[bus.event\]\]' "$work/soak.toml") bus events, 7 reboots)"

# Reports go to files (none must appear); leaks are checked at exit. A small quarantine, so
# that freed memory ASan holds back for use-after-free checks does not read as growth.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:quarantine_size_mb=16:log_path=$work/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$work/ubsan"
start=$SECONDS
printf '[imu]\nsample_rate_hz = %s\n' "$rate" > "$work/rimud.toml"  # the rest at its defaults
"$rimud" --config "$work/rimud.toml" --replay "$work/soak.log" --speed max > "$work/health.jsonl" 2> "$work/stderr" &
pid=$!
: > "$work/rss"
while kill -0 "$pid" 2>/dev/null; do
  awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null >> "$work/rss" || true
  sleep 1
done
status=0
wait "$pid" || status=$?
wall=$((SECONDS - start))
reports=$(cat "$work"/asan.* "$work"/ubsan.* 2>/dev/null | grep -c 'ERROR: \|runtime error' || true)

n=$(grep -c . "$work/rss" || true)
summary=$(sort -n "$work/rss" | awk -v first="$(head -1 "$work/rss")" -v last="$(tail -1 "$work/rss")" \
  '{a[NR]=$1} END {printf "RSS (kB, %d samples, 1 s apart): first %d, median %d, last %d, max %d", NR, first, a[int((NR+1)/2)], last, a[NR]}')
flat=$(awk -v n="$n" 'NR <= n/2 {if ($1 > a) a = $1} NR > n/2 {if ($1 > b) b = $1}
  END {if (n < 4) {print "short"} else if (b <= a * 1.10 + 4096) {print "flat"} else {printf "grew (first half max %d kB, second half max %d kB)", a, b}}' "$work/rss")
echo "soak: rimud exit $status in $wall s wall; $(tail -1 "$work/stderr")"
echo "soak: sanitizer reports: $reports; $summary; memory $flat"
final=$(tail -1 "$work/health.jsonl" | python3 -c 'import json,sys; print(" ".join(s["state"] for s in json.load(sys.stdin)["sensors"]))' 2>/dev/null || echo '?')
expected=$(python3 -c 'import sys,tomllib; print(" ".join(tomllib.load(open(sys.argv[1],"rb"))["expected"]["states"]))' "$work/soak.toml" 2>/dev/null ||
           sed -n 's/^states = \[\(.*\)\]/\1/p' "$work/soak.toml" | tr -d '",')
echo "soak: final states: $final (expected: $expected)"
if [[ $reports != 0 ]]; then cat "$work"/asan.* "$work"/ubsan.* 2>/dev/null | head -60; fi
[[ $status == 0 && $reports == 0 && ( $flat == flat || $flat == short ) && $final == "$expected" ]]
