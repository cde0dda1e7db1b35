#!/usr/bin/env bash
# rimud --replay --speed max against can-utils' log2asc on the same candump log, side by side
# in one run (docs/performance.md, "## rimud"). Both read the whole log; log2asc converts
# every frame to ASC text, rimud runs the pipeline (decode, route, align, health engine) and
# writes the health timeline. Alternates the two, REPS times each, and prints medians of wall
# time and of CPU time (user + sys; less disturbed by other load on a shared machine), the
# frames/s both give, and rimud's peak RSS.
#
#   bench/daemon/replay_vs_log2asc.sh BUILD_DIR [SECONDS [REPS]]
#
# The log is SECONDS (default 300) of 7 nodes at 1 kHz from rimu-sim (healthy_dynamic).
set -euo pipefail
build=${1:?build directory}
seconds=${2:-300}
reps=${3:-5}
here=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/rimud-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
log=$work/bench.log
"$build/tools/sim/rimu-sim" "$here/tests/scenarios/healthy_dynamic.toml" --rate-hz 1000 --duration-s "$seconds" -o "$log"
printf '[imu]\nsample_rate_hz = 1000\n' > "$work/rimud.toml"
frames=$(grep -c '^(' "$log")
echo "log: $seconds s, 7 nodes, 1 kHz: $frames frames, $(du -h "$log" | cut -f1)"

measure() {  # prints "wall cpu maxrss_kib"
  /usr/bin/time -f '%e %U %S %M' -o "$work/time" "$@" > /dev/null 2> "$work/stderr" || {
    cat "$work/stderr" >&2
    exit 1
  }
  read -r wall user sys rss < "$work/time"
  echo "$wall $(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}') $rss"
}

: > "$work/rimud.txt"
: > "$work/log2asc.txt"
for ((i = 1; i <= reps; i++)); do
  measure "$build/daemon/rimud" --replay "$log" --speed max --config "$work/rimud.toml" >> "$work/rimud.txt"
  measure log2asc -I "$log" -O /dev/null can0 >> "$work/log2asc.txt"
done

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
report() {
  local name=$1 file=$2
  local wall cpu rss
  wall=$(cut -d' ' -f1 "$file" | median)
  cpu=$(cut -d' ' -f2 "$file" | median)
  rss=$(cut -d' ' -f3 "$file" | sort -g | tail -1)
  awk -v n="$name" -v w="$wall" -v c="$cpu" -v r="$rss" -v f="$frames" 'BEGIN {
    printf "%-8s median wall %7.3f s (%6.2f M frames/s)  median cpu %7.3f s (%6.2f M frames/s)  peak RSS %6.1f MiB\n",
      n, w, f / w / 1e6, c, f / c / 1e6, r / 1024 }'
  echo "$wall $cpu" > "$work/$name.median"
}
report rimud "$work/rimud.txt"
report log2asc "$work/log2asc.txt"
read -r rw rc < "$work/rimud.median"
read -r lw lc < "$work/log2asc.median"
awk -v rw="$rw" -v rc="$rc" -v lw="$lw" -v lc="$lc" \
  'BEGIN {printf "rimud / log2asc frames/s: %.2fx (wall), %.2fx (cpu)\n", lw / rw, lc / rc}'
