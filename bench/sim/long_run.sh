#!/usr/bin/env bash
# The issue's target case as a whole process: a 1-hour, 7-node, 1 kHz log (25.2 M frames),
# timed and its peak RSS taken with /usr/bin/time -v, several runs, medians printed.
#
#   bash bench/sim/long_run.sh [BUILD_DIR] [RUNS] [OUTPUT]
#
# OUTPUT defaults to a file in /tmp (about 1.1 GB, removed afterwards); give /dev/null to
# leave the disk out. A 60 s run is measured too, to show the memory does not grow with length.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
runs=${2:-5}
output=${3:-/tmp/rimu-sim-long-run.$$.log}
sim="$build/tools/sim/rimu-sim"
[[ -x $sim ]] || { echo "long_run.sh: $sim not built" >&2; exit 2; }
scenario=$(mktemp /tmp/rimu-sim-long-run.XXXXXX.toml)
truth=$(mktemp /tmp/rimu-sim-long-run.XXXXXX.json)
trap 'rm -f "$scenario" "$truth" "/tmp/rimu-sim-long-run.$$.log"' EXIT
cat >"$scenario" <<'TOML'
[scenario]
duration_s = 3600
rate_hz = 1000
seed = 1
[sensors]
bias_walk_mps2_per_sqrt_s = 0.0002
TOML

median() { sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

measure() {  # duration_s label
  local duration=$1 label=$2 walls=() users=() rss=() frames=0
  for ((i = 0; i < runs; i++)); do
    local report
    report=$( { /usr/bin/time -v "$sim" "$scenario" --duration-s "$duration" -o "$output" --truth "$truth" >/dev/null; } 2>&1 )
    walls+=("$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (j = 1; j <= n; j++) s = s * 60 + p[j]; print s}' <<<"$report")")
    users+=("$(awk -F': ' '/User time/ {u = $2} /System time/ {s = $2} END {print u + s}' <<<"$report")")
    rss+=("$(awk -F': ' '/Maximum resident set size/ {print $2}' <<<"$report")")
  done
  # The truth's count of log lines (the truth is written in the same run, a few kB).
  frames=$(grep -m1 -o '"frames": [0-9]*' "$truth" | grep -o '[0-9]*$')
  local wall cpu peak
  wall=$(printf '%s\n' "${walls[@]}" | median)
  cpu=$(printf '%s\n' "${users[@]}" | median)
  peak=$(printf '%s\n' "${rss[@]}" | median)
  printf '%-8s %d runs: %s frames, median wall %.2f s (%.2f M frames/s), median CPU (user+sys) %.2f s (%.2f M frames/s), median peak RSS %s kB\n' \
    "$label" "$runs" "$frames" "$wall" "$(awk -v f="$frames" -v t="$wall" 'BEGIN {print f / t / 1e6}')" \
    "$cpu" "$(awk -v f="$frames" -v t="$cpu" 'BEGIN {print f / t / 1e6}')" "$peak"
}

echo "rimu-sim 7 nodes, 1 kHz, output $output ($(nproc) cores, load: $(cut -d' ' -f1-3 /proc/loadavg))"
measure 60 "60 s"
measure 3600 "1 hour"
