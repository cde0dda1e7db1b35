#!/usr/bin/env bash
# The live half of the soak run (issue 17): what a replay cannot exercise. The live rimud on a
# kind = "virtual" FIFO source, fed by rimu-sim's frames at real time (stamped with the host
# clock as a kernel would), recording every frame with a small rotation size (64 KiB, one
# rotation every ~2 s, where 64 MiB at 100 Hz rotate every ~40 min; SOAK_ROTATE_BYTES, down
# to 4096: 7-8 a second, each with its fdatasyncs), while the FIFO's
# writer goes away for a second and comes back every 15 s (runs under 38 s: every 0.4 of it) (the frames of the gap are lost,
# as an unplugged adapter's would be), idle clients come and go on the health socket and
# rimuctl health must be answered. Passes when rimud exits 0 on SIGTERM, the sanitizers (if
# rimud has them) report nothing, RSS stays flat, the frames recorded across every rotated
# file are exactly the frames fed (times, identifiers and data, in order), the recorder
# dropped none, and the end state is the expected one (the biased node faulty).
#
#   bash scripts/soak-live.sh SIM_BUILD RIMUD_BUILD [DURATION_S] [SEED]
#
# Defaults: 60 s, seed 1 (at most ~110 s: the recorder keeps 1000 rotated files, and the
# check needs them all). Real time: the live loop times its epochs against the host clock,
# so frames stamped ahead of it wait for it, and frames stamped as they are written would
# squeeze the nodes' rate. SOAK_KEEP=DIR keeps the scenario, health lines, stderr, RSS
# samples, client log and STATS there.
set -euo pipefail
cd "$(dirname "$0")/.."
sim=${1:?SIM_BUILD}/tools/sim/rimu-sim
rimuctl=$1/tools/rimuctl/rimuctl
rimud=${2:?RIMUD_BUILD}/daemon/rimud
duration=${3:-60}
seed=${4:-1}
rotate=${SOAK_ROTATE_BYTES:-65536}
for b in "$sim" "$rimuctl" "$rimud"; do [[ -x $b ]] || { echo "soak-live.sh: $b not built" >&2; exit 2; }; done
(( duration >= 10 && duration <= 110 )) || { echo "soak-live.sh: DURATION_S must be 10 .. 110" >&2; exit 2; }
sanitized=0
[[ $(nm "$rimud" 2>/dev/null | grep -c __asan_init) != 0 ]] && sanitized=1
work=$(mktemp -d /tmp/rimud-soak-live.XXXXXX)
feeder='' clients='' pid=''
cleanup() {
  for p in $feeder $clients $pid; do kill "$p" 2>/dev/null || true; done
  if [[ -n ${SOAK_KEEP:-} ]]; then
    mkdir -p "$SOAK_KEEP"
    cp "$work"/live.toml "$work"/rimud.toml "$work"/health.jsonl "$work"/stderr "$work"/rss "$work"/clients.log \
      "$work"/feeder.log "$work"/stats.json "$SOAK_KEEP"/
    cp -r "$work"/rec "$SOAK_KEEP"/ 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# Node faults FDI must not blame, one reboot per node, and one bias at 2/3 it must isolate.
# No bus events or background traffic: they are the replay soak's (scripts/soak.sh), and the
# feeder here writes sample frames only.
python3 - "$duration" "$seed" > "$work/live.toml" <<'PY'
import random, sys
duration, seed = int(sys.argv[1]), int(sys.argv[2])
rng = random.Random(seed)
out = [f"[scenario]\nduration_s = {duration}\nrate_hz = 100\nseed = {seed}\nname = \"soak-live\"",
       "[bus]\nlatency_min_ms = 0.1\nlatency_max_ms = 2.0"]
for node in range(1, 8):
    counter = '\nreboot_counter = "restarts"' if rng.random() < 0.5 else ""
    out.append(f"[[clocks.node]]\nnode = {node}\nreboot_at_s = {rng.uniform(3, duration - 3):.3f}\n"
               f"reboot_gap_s = {rng.uniform(0.01, 0.1):.3f}{counter}")
for i in range(max(1, duration // 10)):
    onset = 2 + i * 10 + rng.uniform(0, 4)
    out.append(f"[[fault]]\nnode = {rng.randint(1, 7)}\nkind = \"{rng.choice(['dropout', 'no_measurement', 'self_test'])}\"\n"
               f"onset_s = {onset:.3f}\nend_s = {onset + rng.uniform(0.5, 3):.3f}")
biased = rng.randint(1, 7)
out.append(f"[[fault]]\nnode = {biased}\nkind = \"bias\"\nonset_s = {duration * 2 / 3:.1f}\nmagnitude_mps2 = 0.3")
states = [("faulty" if k == biased else "ok") for k in range(1, 8)]
out.append(f"[expected]\nstates = {states}".replace("'", '"'))
print("\n\n".join(out))
PY
"$sim" "$work/live.toml" -o "$work/fed.log" >/dev/null
mkfifo "$work/frames.fifo"
cat > "$work/rimud.toml" <<TOML
[imu]
sample_rate_hz = 100

[[source]]
name = "can0"
kind = "virtual"
path = "$work/frames.fifo"

[socket]
path = "$work/rimud.sock"

[recorder]
enabled = true
frames_path = "$work/rec/frames.log"
journal_path = "$work/rec/health.jsonl"
frames_max_bytes = $rotate
frames_keep = 1000
flush_interval_ms = 100
TOML
mkdir "$work/rec"
echo "soak-live: $duration s at 100 Hz, 7 nodes, seed $seed: $(wc -l < "$work/fed.log") frames," \
     "$(grep -c '^\[\[fault\]\]' "$work/live.toml") faults, 7 reboots; rimud sanitized: $sanitized"

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:quarantine_size_mb=16:log_path=$work/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$work/ubsan"
start=$SECONDS
"$rimud" --config "$work/rimud.toml" > "$work/health.jsonl" 2> "$work/stderr" &
pid=$!

# The feeder: each frame at its log time from the start, stamped with the host clock it is
# due at; the writer closes the FIFO for a second every period and reopens it. What it wrote
# goes to fed.used (the recorder's format), for the comparison.
python3 - "$work/fed.log" "$work/frames.fifo" "$work/fed.used" "$work/rimud.sock" "$(( duration < 38 ? duration * 400 : 15000 ))" > "$work/feeder.log" 2>&1 <<'PY' &
import os, re, struct, sys, time
log, fifo, used_path, sock = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
period = int(sys.argv[5]) * 1_000_000  # between the writer's departures
line_re = re.compile(r"^\((\d+)\.(\d+)\) (\S+) ([0-9A-F]{3})#([0-9A-F]*)$")
frames = []
for line in open(log):
    m = line_re.match(line.strip())
    if not m:
        sys.exit(f"feeder: not a standard data frame: {line.strip()}")
    t = int(m[1]) * 1_000_000_000 + int(m[2].ljust(9, "0"))
    frames.append((t, int(m[4], 16), bytes.fromhex(m[5])))
while not os.path.exists(sock):  # rimud is up (and reading its FIFO) once its socket is
    time.sleep(0.05)
t0_log = frames[0][0]
t0_mono, t0_wall = time.monotonic_ns(), time.time_ns() + 50_000_000
def open_writer():
    return os.open(fifo, os.O_WRONLY)
fd, fed, gaps, reopens, next_gap = open_writer(), 0, 0, 0, period
batch, used = bytearray(), open(used_path, "w")
gap_until = None
for t, can_id, data in frames:
    offset = t - t0_log
    if gap_until is not None and offset >= gap_until:
        fd, gap_until = open_writer(), None
        reopens += 1
    if gap_until is None and offset >= next_gap:
        os.close(fd)
        gap_until, next_gap = offset + 1_000_000_000, next_gap + period
        gaps += 1
    if gap_until is not None:
        continue  # the writer is gone: this frame is lost
    due = t0_mono + offset + 50_000_000
    delay = due - time.monotonic_ns()
    if delay > 2_000_000:
        if batch:
            os.write(fd, batch)
            batch.clear()
        time.sleep(delay / 1e9)
    host = (t0_wall + offset) // 1000 * 1000  # the recorder writes microseconds
    batch += struct.pack("<qIBBBB", host, can_id, 0, len(data), 0, 0xA5) + data.ljust(64, b"\0")
    used.write(f"{host // 1_000_000_000}.{host % 1_000_000_000:09d} {can_id:03X} {data.hex().upper()}\n")
    fed += 1
if batch:
    os.write(fd, batch)
os.close(fd)
used.close()
print(f"fed {fed} frames, writer gone {gaps} times for 1 s (frames lost there not counted), reopened {reopens} times")
PY
feeder=$!

# Idle clients and a `rimuctl health` every 5 s (scripts/soak_clients.py) while the feed runs.
python3 scripts/soak_clients.py "$work/rimud.sock" "$rimuctl" "$feeder" --seed 2 --timeout 10 > "$work/clients.log" 2>&1 &
clients=$!

: > "$work/rss"
while kill -0 "$feeder" 2>/dev/null; do
  awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null >> "$work/rss" || true
  sleep 1
done
feeder_status=0
wait "$feeder" || feeder_status=$?
feeder=''
wait "$clients" || true
clients=''
# The last epochs out (the latency budget is 20 ms), then the counters and a clean stop.
sleep 0.5
"$rimuctl" --socket "$work/rimud.sock" stats --json > "$work/stats.json" 2>&1 || true
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=''
wall=$((SECONDS - start))
reports=$(cat "$work"/asan.* "$work"/ubsan.* 2>/dev/null | grep -c 'ERROR: \|runtime error' || true)
n=$(grep -c . "$work/rss" || true)
summary=$(sort -n "$work/rss" | awk -v first="$(head -1 "$work/rss")" -v last="$(tail -1 "$work/rss")" \
  '{a[NR]=$1} END {printf "RSS (kB, %d samples, 1 s apart): first %d, median %d, last %d, max %d", NR, first, a[int((NR+1)/2)], last, a[NR]}')
flat=$(awk -v n="$n" 'NR <= n/2 {if ($1 > a) a = $1} NR > n/2 {if ($1 > b) b = $1}
  END {if (n < 4) {print "short"} else if (b <= a * 1.10 + 4096) {print "flat"} else {printf "grew (first half max %d kB, second half max %d kB)", a, b}}' "$work/rss")

# The recording, oldest file first (frames.log.N .. .1, then frames.log), in the feeder's form.
rotated=$(ls "$work/rec" | grep -c '^frames\.log\.[0-9]*$' || true)
for ((i = rotated; i >= 1; i--)); do cat "$work/rec/frames.log.$i"; done > "$work/recorded.log"
cat "$work/rec/frames.log" >> "$work/recorded.log"
sed -E 's/^\(([0-9]+)\.([0-9]+)\) [^ ]+ ([0-9A-F]{3})#([0-9A-F]*)$/\1.\2 \3 \4/' "$work/recorded.log" |
  awk '{split($1, t, "."); printf "%s.%s %s %s\n", t[1], substr(t[2] "000000000", 1, 9), $2, $3}' > "$work/recorded.used"
recorded=$(wc -l < "$work/recorded.used")
fed=$(wc -l < "$work/fed.used")
same=no
cmp -s "$work/fed.used" "$work/recorded.used" && same=yes
dropped=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1])).get("recorder",{}); print(r.get("frames_dropped",0))' "$work/stats.json" 2>/dev/null || echo '?')
# The journal (rotated like the frames) has the health changes; the end state is the last one
# before the feed ended (after it the nodes go stale, as they should).
final=$(python3 - "$work/rec" "$(tail -1 "$work/fed.used" | cut -d' ' -f1)" <<'PY' 2>/dev/null || echo '?'
import datetime, json, os, sys
rec, end = sys.argv[1], float(sys.argv[2])
names = sorted((n for n in os.listdir(rec) if n.startswith("health.jsonl.")), key=lambda n: -int(n.rsplit(".", 1)[1]))
last = None
for name in names + ["health.jsonl"]:
    for line in open(os.path.join(rec, name)):
        h = json.loads(line)
        if datetime.datetime.fromisoformat(h["time"].replace("Z", "+00:00")).timestamp() <= end:
            last = h
print(" ".join(s["state"] for s in last["sensors"]))
PY
)
expected=$(sed -n 's/^states = \[\(.*\)\]/\1/p' "$work/live.toml" | tr -d '",')
refused=$(sed -n 's/.*, refused \([0-9]*\)$/\1/p' "$work/clients.log" | head -1)
echo "soak-live: rimud exit $status in $wall s wall; $(tail -1 "$work/stderr")"
echo "soak-live: feeder: $(tail -1 "$work/feeder.log")"
echo "soak-live: recorder: $rotated rotations kept, $recorded frames recorded, $fed fed, identical: $same; dropped (STATS): $dropped"
echo "soak-live: sanitizer reports: $reports; $summary; memory $flat"
echo "soak-live: clients: $(head -1 "$work/clients.log")"
echo "soak-live: final states: $final (expected: $expected)"
if [[ $reports != 0 ]]; then cat "$work"/asan.* "$work"/ubsan.* 2>/dev/null | head -60; fi
if [[ $same != yes ]]; then diff "$work/fed.used" "$work/recorded.used" | head -10; fi
ok=1
[[ $status == 0 && $feeder_status == 0 ]] || { echo "soak-live: FAIL: rimud or the feeder exited non-zero"; tail -5 "$work/stderr" "$work/feeder.log"; ok=0; }
[[ $reports == 0 ]] || { echo "soak-live: FAIL: sanitizer reports"; ok=0; }
[[ $flat == flat || $flat == short ]] || { echo "soak-live: FAIL: memory $flat"; ok=0; }
[[ $same == yes && $rotated -ge 5 && $dropped == 0 ]] || { echo "soak-live: FAIL: the recording is not what was fed"; ok=0; }
[[ $final == "$expected" ]] || { echo "soak-live: FAIL: final states"; ok=0; }
[[ ${refused:-x} == 0 ]] || { echo "soak-live: FAIL: health queries refused"; cat "$work/clients.log"; ok=0; }
[[ $ok == 1 ]] && echo "soak-live: PASS"
[[ $ok == 1 ]]
