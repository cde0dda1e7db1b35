#!/usr/bin/env bash
# Whole-process wall time of rimu-mc, as a user sees it: the median of repeated runs (the
# machine is shared, so single runs are noise).
#   bash bench/mc/time-rimu-mc.sh BUILD_DIR [RUNS]
# Prints the median of `rimu-mc table2 --paper` (60,000 trials) over RUNS runs (default 21),
# and of the whole reproduction without plots (scripts/reproduce-paper.sh --skip-plots, into
# a scratch directory) and with plots, over 5 runs each.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:?usage: time-rimu-mc.sh BUILD_DIR [RUNS]}
runs=${2:-21}
mc=$build/tools/mc/rimu-mc
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

median_seconds() {  # runs "$@" $n times, prints the median wall time in seconds
  local n=$1; shift
  local times=()
  for ((i = 0; i < n; ++i)); do
    local start end
    start=$(date +%s%N)
    "$@" >/dev/null
    end=$(date +%s%N)
    times+=($((end - start)))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR] = $1} END {printf "%.3f\n", a[int((NR + 1) / 2)] / 1e9}'
}

echo "table2 --paper (60,000 trials), median of $runs: $(median_seconds "$runs" "$mc" table2 --paper) s"
echo "reproduce-paper.sh --skip-plots, median of 5: $(median_seconds 5 bash scripts/reproduce-paper.sh --build-dir "$build" --out-dir "$scratch" --skip-plots) s"
echo "reproduce-paper.sh with plots, median of 5: $(median_seconds 5 bash scripts/reproduce-paper.sh --build-dir "$build" --out-dir "$scratch") s"
