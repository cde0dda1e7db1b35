#!/usr/bin/env bash
# Issue 14's real-flight figures (docs/fdi.md, "Real flight dynamics"): rimu-sim flies the
# EuRoC flights of tests/scenarios/flights/ into `rimud --replay --speed max`.
#
#   scripts/flight-figures.sh [--hours H] [--seeds N] [--only healthy|faults|hour|fd]... [--write-doc]
#   scripts/flight-figures.sh --check-minutes M     (CTest flight.stat.healthy: exit 1 on a false isolation)
#
# --hours: healthy flight-hours per rate/bandwidth (default 1; the goal is 0 isolations in
# >= 10); --seeds: seeds per flight and rate/bandwidth (default 2); --write-doc replaces the
# generated part of docs/fdi.md and docs/figures/flight_fd_chi2.png. BUILD (default build/)
# must have rimu-sim and rimud; RIMU_REAL_DATA_DIR (default ../shared/real-data) holds imu/.
# Runs at nice 10: it is a long experiment on a shared machine.
set -euo pipefail
source_dir=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$source_dir/build}
real_data=${RIMU_REAL_DATA_DIR:-$source_dir/../shared/real-data}
[[ -d $real_data/imu ]] || { echo "flight-figures: no imu/ in $real_data (set RIMU_REAL_DATA_DIR)" >&2; exit 66; }
args=()
for a in "$@"; do
  if [[ $a == --write-doc ]]; then args+=(--doc "$source_dir/docs/fdi.md"); else args+=("$a"); fi
done
exec nice -n 10 python3 "$source_dir/scripts/flight_figures.py" --source "$source_dir" --build "$build" \
  --real-data "$real_data" "${args[@]}"
