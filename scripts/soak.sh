#!/usr/bin/env bash
# The soak run (issues 8 and 17): a long flight with random faults injected, streamed from
# rimu-sim through a FIFO into the real rimud replaying at --speed max (a week of frames is
# ~20 GB as a file; nothing is written to disk), with idle clients coming and going on the
# health socket throughout. Passes when rimud exits 0, the sanitizers (if rimud has them)
# report nothing, memory stays flat (the largest RSS of the second half of the run is within
# 10 % + 4 MiB of the largest of the first half), rimud read every line rimu-sim wrote, the
# end state is the expected one, and every health query during the run was answered. Prints
# the figures docs/robustness.md quotes ("Soak run").
#
#   bash scripts/soak.sh SIM_BUILD RIMUD_BUILD [DURATION_S] [RATE_HZ] [SEED]
#
# SIM_BUILD holds tools/sim/rimu-sim and tools/rimuctl/rimuctl (any build; release is
# quicker), RIMUD_BUILD daemon/rimud: a release build, or one with -DRIMUD_SANITIZE=ON (then
# ASan/UBSan/LeakSanitizer reports are checked). Defaults: 3600 s at 100 Hz, seed 1. The log
# time is cut into segments of at most a day (SOAK_SEGMENT_S), each a rimu-sim run continuing
# the last one's timestamps: at every boundary every node's clock steps to a new offset and
# phase and its counter jumps (a node clock step), besides each segment's reboots, and the
# host's clock steps too (the log's receive times jump, as a recorder's do across a `date -s`
# or an NTP step): SOAK_HOST_STEP_S (default 90) forward at odd boundaries, half of it back
# at even ones; 0 for none. Set
# SOAK_REQUIRE_ASAN=1 to refuse a rimud without ASan. SOAK_KEEP=DIR keeps the scenarios,
# truths, rimud's health lines and stderr, the RSS samples and the client log there.
set -euo pipefail
cd "$(dirname "$0")/.."
sim=${1:?SIM_BUILD}/tools/sim/rimu-sim
rimuctl=$1/tools/rimuctl/rimuctl
rimud=${2:?RIMUD_BUILD}/daemon/rimud
duration=${3:-3600}
rate=${4:-100}
seed=${5:-1}
segment=${SOAK_SEGMENT_S:-86400}
host_step=${SOAK_HOST_STEP_S:-90}
for b in "$sim" "$rimuctl" "$rimud"; do [[ -x $b ]] || { echo "soak.sh: $b not built" >&2; exit 2; }; done
sanitized=0
[[ $(nm "$rimud" 2>/dev/null | grep -c __asan_init) != 0 ]] && sanitized=1
if [[ ${SOAK_REQUIRE_ASAN:-0} == 1 && $sanitized == 0 ]]; then echo "soak.sh: $rimud is not built with ASan" >&2; exit 2; fi
work=$(mktemp -d /tmp/rimud-soak.XXXXXX)
feeder='' clients='' pid=''
cleanup() {
  for p in $feeder $clients $pid; do kill "$p" 2>/dev/null || true; done
  if [[ -n ${SOAK_KEEP:-} ]]; then
    mkdir -p "$SOAK_KEEP"
    cp "$work"/seg*.toml "$work"/seg*.truth.json "$work"/health.jsonl "$work"/stderr "$work"/rss "$work"/clients.log "$SOAK_KEEP"/ 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# The faults, drawn from the seed, per segment: every node reboots once (half of them
# restarting their counter); one temporary fault a minute of the kinds FDI must not blame
# (dropouts, INT32_MIN, self-test and over-temperature flags) on random nodes; bus events
# (warning, passive, bus-off for up to 1 s, overflows) and a busy, lossy bus throughout. In
# the last segment only, two that FDI must isolate (a bias at 2/3 of it, a ramp at 5/6, on two
# nodes): passing needs exactly those two faulty at the end, so nothing before them may have
# latched.
python3 - "$duration" "$rate" "$seed" "$segment" "$work" "$host_step" <<'PY'
import random, sys
duration, rate, seed, segment, work = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
host_step = float(sys.argv[6])
rng = random.Random(seed)
starts = list(range(0, duration, segment))
host_offset = 0.0  # the host clock's error so far, in the log's receive times
for index, begin in enumerate(starts):
    if index > 0:
        host_offset += host_step if index % 2 == 1 else -host_step / 2
    length = min(segment, duration - begin)
    last = index == len(starts) - 1
    edge = min(60.0, length / 4)
    out = [f"[scenario]\nduration_s = {length}\nrate_hz = {rate}\nseed = {seed * 1000 + index}\n"
           f"name = \"soak-{index}\"\nstart_time_s = {1700000000 + begin + host_offset:.6f}",
           "[bus]\nlatency_min_ms = 0.1\nlatency_max_ms = 4.0\ntail_probability = 0.002\ntail_max_ms = 30.0\n"
           "drop_rate = 0.0005",
           "[bus.background]\nstandard_hz = 20.0\nextended_hz = 5.0\nremote_hz = 1.0\nfd_hz = 2.0\nwrong_length_hz = 1.0"]
    for node in range(1, 8):
        counter = '\nreboot_counter = "restarts"' if rng.random() < 0.5 else ""
        out.append(f"[[clocks.node]]\nnode = {node}\nreboot_at_s = {rng.uniform(edge, length - edge):.3f}\n"
                   f"reboot_gap_s = {rng.uniform(0.01, 0.1):.3f}{counter}")
    kinds = ["dropout", "no_measurement", "self_test", "over_temperature"]
    faults = max(1, length // 60)
    for i in range(faults):
        onset = edge / 6 + i * (length * 0.9 - edge) / faults + rng.uniform(0, edge / 2)
        out.append(f"[[fault]]\nnode = {rng.randint(1, 7)}\nkind = \"{rng.choice(kinds)}\"\nonset_s = {onset:.3f}\n"
                   f"end_s = {onset + rng.uniform(1, 20):.3f}")
    biased, ramped = rng.sample(range(1, 8), 2)
    if last:
        out.append(f"[[fault]]\nnode = {biased}\nkind = \"bias\"\nonset_s = {length * 2 / 3:.1f}\nmagnitude_mps2 = 0.3")
        out.append(f"[[fault]]\nnode = {ramped}\nkind = \"ramp\"\nonset_s = {length * 5 / 6:.1f}\n"
                   "rate_mps2_per_s = 0.01")
        # For the check at the end: the nodes that must end faulty, and only they.
        states = [("faulty" if k in (biased, ramped) else "ok") for k in range(1, 8)]
        out.append(f"[expected]\nstates = {states}".replace("'", '"'))
    for i in range(max(1, length // 120)):
        kind = rng.choice(["error_warning", "error_passive", "error_active", "rx_overflow", "bus_error"])
        out.append(f"[[bus.event]]\nat_s = {rng.uniform(5, length - 5):.3f}\nkind = \"{kind}\"")
    for i in range(length // 900 + 1):
        # rimu-sim sends the restart after off_for_s.
        out.append(f"[[bus.event]]\nat_s = {rng.uniform(edge / 2, length - edge / 2):.3f}\nkind = \"bus_off\"\n"
                   f"off_for_s = {rng.uniform(0.1, 1.0):.2f}")
    with open(f"{work}/seg{index:03d}.toml", "w") as f:
        f.write("\n\n".join(out) + "\n")
PY
segments=("$work"/seg*.toml)
echo "soak: $duration s at $rate Hz, 7 nodes, seed $seed, ${#segments[@]} segment(s) of <= $segment s:" \
     "$(cat "${segments[@]}" | grep -c '^\[\[fault\]\]') faults, $(cat "${segments[@]}" | grep -c '^\[\[bus.event\]\]') bus events," \
     "$((7 * ${#segments[@]})) reboots, $((7 * (${#segments[@]} - 1))) node clock steps between segments; rimud sanitized: $sanitized"

# Reports go to files (none must appear); leaks are checked at exit. A small quarantine, so
# that freed memory ASan holds back for use-after-free checks does not read as growth.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:quarantine_size_mb=16:log_path=$work/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$work/ubsan"
start=$SECONDS
printf '[imu]\nsample_rate_hz = %s\n' "$rate" > "$work/rimud.toml"  # the rest at its defaults
mkfifo "$work/log.fifo" "$work/clients.ready"
# The flight starts once the clients are on the socket (rimud serves it before the FIFO has
# a writer): a short run is over in seconds.
(read -r _ < "$work/clients.ready"; for s in "${segments[@]}"; do "$sim" "$s" -o - --truth "${s%.toml}.truth.json"; done) > "$work/log.fifo" &
feeder=$!
"$rimud" --config "$work/rimud.toml" --replay "$work/log.fifo" --speed max --socket "$work/rimud.sock" \
  > "$work/health.jsonl" 2> "$work/stderr" &
pid=$!

# Clients on the health socket while the flight streams (scripts/soak_clients.py): every
# second 16 connections that never send a byte, each held 1-8 s, and every 5 s an operator's
# `rimuctl health`, which must be answered within 10 s (a local lockout would refuse it; so
# would a replay whose reading of the FIFO held the loop that serves the socket).
python3 scripts/soak_clients.py "$work/rimud.sock" "$rimuctl" "$pid" --seed 1 --timeout 10 \
  --ready "$work/clients.ready" --forgive-end > "$work/clients.log" 2>&1 &
clients=$!

: > "$work/rss"
rimud_cpu='?' rimud_switches='?' rimud_queued='?' hz=$(getconf CLK_TCK)
while kill -0 "$pid" 2>/dev/null; do
  awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null >> "$work/rss" || true
  # rimud's own CPU time (user + system, s) and its waits (voluntary context switches of all
  # its threads), last seen.
  seen=$(awk -v hz="$hz" '{printf "%.1f", ($14 + $15) / hz}' "/proc/$pid/stat" 2>/dev/null || true)
  [[ -n $seen ]] && rimud_cpu=$seen
  seen=$(cat /proc/"$pid"/task/*/status 2>/dev/null | awk '/^voluntary_ctxt_switches:/ {n += $2} END {if (n) print n}' || true)
  [[ -n $seen ]] && rimud_switches=$seen
  # Time its threads were runnable but waited for a core (schedstat's second field, ns).
  seen=$(cat /proc/"$pid"/task/*/schedstat 2>/dev/null | awk '{n += $2} END {if (n) printf "%.1f", n / 1e9}' || true)
  [[ -n $seen ]] && rimud_queued=$seen
  sleep 1
done
status=0
wait "$pid" || status=$?
pid=''
feeder_status=0
wait "$feeder" || feeder_status=$?
feeder=''
wait "$clients" || true
clients=''
wall=$((SECONDS - start))
# CPU of every process the run waited for (rimu-sim, rimud, the clients and their rimuctl).
times > "$work/times"  # not in a pipe: a subshell's children are not the run's
cpu=$(tail -1 "$work/times" | awk '{split($1, u, "m"); split($2, s, "m"); printf "%.0f", u[1] * 60 + u[2] + s[1] * 60 + s[2]}')
reports=$(cat "$work"/asan.* "$work"/ubsan.* 2>/dev/null | grep -c 'ERROR: \|runtime error' || true)

n=$(grep -c . "$work/rss" || true)
summary=$(sort -n "$work/rss" | awk -v first="$(head -1 "$work/rss")" -v last="$(tail -1 "$work/rss")" \
  '{a[NR]=$1} END {printf "RSS (kB, %d samples, 1 s apart): first %d, median %d, last %d, max %d", NR, first, a[int((NR+1)/2)], last, a[NR]}')
series=$(awk '{a[NR]=$1} END {for (i = 1; i <= 10; i++) {k = int(NR * i / 10); if (k < 1) k = 1; printf "%s%d", (i > 1 ? " " : ""), a[k]}}' "$work/rss")
flat=$(awk -v n="$n" 'NR <= n/2 {if ($1 > a) a = $1} NR > n/2 {if ($1 > b) b = $1}
  END {if (n < 4) {print "short"} else if (b <= a * 1.10 + 4096) {print "flat"} else {printf "grew (first half max %d kB, second half max %d kB)", a, b}}' "$work/rss")
# What was fed (every line of every segment, from the truths) against what rimud read.
fed=$(python3 -c 'import json,sys; print(sum(json.load(open(p))["log"]["frames"] for p in sys.argv[1:]))' "$work"/seg*.truth.json 2>/dev/null || echo '?')
read_lines=$(sed -n 's/^rimud: replayed [^:]*: \([0-9]*\) lines, \([0-9]*\) frames,.*/\1 \2/p' "$work/stderr" | tail -1)
echo "soak: rimud exit $status in $wall s wall, $cpu s CPU in all (rimud ${rimud_cpu} s, and $rimud_queued s runnable but waiting for a core; $rimud_switches waits for input or the socket); rimu-sim exit $feeder_status; $(grep '^rimud: replayed' "$work/stderr" | tail -1)"
echo "soak: frames fed $fed; lines and frames rimud read: ${read_lines:-?}"
echo "soak: sanitizer reports: $reports; $summary; memory $flat"
echo "soak: RSS kB at each tenth of the run: $series"
echo "soak: clients: $(head -1 "$work/clients.log")"
final=$(tail -1 "$work/health.jsonl" | python3 -c 'import json,sys; print(" ".join(s["state"] for s in json.load(sys.stdin)["sensors"]))' 2>/dev/null || echo '?')
expected=$(python3 -c 'import sys,tomllib; print(" ".join(tomllib.load(open(sys.argv[1],"rb"))["expected"]["states"]))' "${segments[-1]}" 2>/dev/null ||
           sed -n 's/^states = \[\(.*\)\]/\1/p' "${segments[-1]}" | tr -d '",')
echo "soak: final states: $final (expected: $expected)"
if [[ $reports != 0 ]]; then cat "$work"/asan.* "$work"/ubsan.* 2>/dev/null | head -60; fi
if [[ $status != 0 ]]; then tail -20 "$work/stderr"; fi
refused=$(sed -n 's/.*, refused \([0-9]*\)$/\1/p' "$work/clients.log" | head -1)
ok=1
[[ $status == 0 && $feeder_status == 0 ]] || { echo "soak: FAIL: rimud or rimu-sim exited non-zero"; ok=0; }
[[ $reports == 0 ]] || { echo "soak: FAIL: sanitizer reports"; ok=0; }
[[ $flat == flat || $flat == short ]] || { echo "soak: FAIL: memory $flat"; ok=0; }
[[ "$fed $fed" == "${read_lines:-x}" ]] || { echo "soak: FAIL: frames fed $fed, lines and frames read ${read_lines:-none}"; ok=0; }
[[ $final == "$expected" ]] || { echo "soak: FAIL: final states"; ok=0; }
answered=$(sed -n 's/.*, answered \([0-9]*\) .*/\1/p' "$work/clients.log" | head -1)
[[ ${refused:-x} == 0 && ${answered:-0} -ge 1 ]] || { echo "soak: FAIL: health queries refused or none answered"; cat "$work/clients.log"; ok=0; }
[[ $ok == 1 ]] && echo "soak: PASS"
[[ $ok == 1 ]]
