#!/usr/bin/env bash
# A healthy hour at 1 kHz through rimud: the one-hour flight of issue 6 (rimu-sim's
# healthy_dynamic, 7 nodes, MEMS bias walk 2e-4 m/s^2/sqrt(s), 25.2 M frames), replayed at
# --speed max with the daemon's defaults at 1 kHz, and once more with bias tracking off
# (fdi.bias_time_constant_epochs = 0) to show what the tracking is for. Prints, per run, the
# isolations and suspect episodes in the HEALTH timeline, the wall/CPU time and peak RSS.
# Exits non-zero if the default run isolates or suspects anything.
#
#   bash bench/daemon/long_healthy_flight.sh [BUILD_DIR] [DURATION_S]
#
# Needs about 1.2 GB in $TMPDIR (the log is removed afterwards).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
duration_s=${2:-3600}
sim=$build/tools/sim/rimu-sim
rimud=$build/daemon/rimud
for b in "$sim" "$rimud"; do [[ -x $b ]] || { echo "long_healthy_flight.sh: $b not built" >&2; exit 2; }; done
work=$(mktemp -d "${TMPDIR:-/tmp}/rimud-long-flight.XXXXXX")
trap 'rm -rf "$work"' EXIT

printf '[imu]\nsample_rate_hz = 1000\n' >"$work/on.toml"
printf '[imu]\nsample_rate_hz = 1000\n[fdi]\nbias_time_constant_epochs = 0\n' >"$work/off.toml"
"$sim" tests/scenarios/healthy_dynamic.toml --rate-hz 1000 --duration-s "$duration_s" \
  -o "$work/flight.log" --truth "$work/flight.truth.json"

# Isolations: transitions into faulty; suspect episodes: transitions into suspect.
count_transitions() {  # health.jsonl state
  python3 - "$1" "$2" <<'PY'
import json, sys
path, state = sys.argv[1], sys.argv[2]
last, count = {}, 0
for line in open(path):
    for s in json.loads(line)["sensors"]:
        if s["state"] == state and last.get(s["id"]) != state:
            count += 1
        last[s["id"]] = s["state"]
print(count)
PY
}

status=0
for run in on off; do
  /usr/bin/time -f '%e %U %S %M' -o "$work/$run.time" \
    "$rimud" --replay "$work/flight.log" --speed max --config "$work/$run.toml" >"$work/$run.jsonl" 2>"$work/$run.err"
  read -r wall user sys rss <"$work/$run.time"
  isolations=$(count_transitions "$work/$run.jsonl" faulty)
  suspects=$(count_transitions "$work/$run.jsonl" suspect)
  label="bias tracking on (default)"
  [[ $run == off ]] && label="bias tracking off"
  printf '%-27s %s s at 1 kHz: %s isolations, %s suspect episodes, %s HEALTH lines; %s s wall, %s s CPU, peak RSS %s KiB\n' \
    "$label" "$duration_s" "$isolations" "$suspects" "$(wc -l <"$work/$run.jsonl")" "$wall" \
    "$(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}')" "$rss"
  if [[ $run == on && ($isolations != 0 || $suspects != 0) ]]; then status=1; fi
done
exit $status
