#!/usr/bin/env bash
# The sequential detector's target rows of docs/fdi.md section 4 (issues 14 and 15), with
# `rimu-mc online`, 4,000 trials per row, horizon 50 epochs (3 for the F/N 10 row), under
# each condition: at rest; manoeuvring (--manoeuvre 2); manoeuvring with the bias walk on
# (--bias-walk 2e-4); manoeuvring with a 2 ms rms timing error whose sigma the readings report
# (--timing-error 2e-3), and the same error unreported. Prints one CSV (the condition first).
#
#   bash tools/mc/detector-rows.sh [--build-dir DIR] [--trials N]
set -euo pipefail
source "$(dirname "$0")/../../scripts/tool-preamble.sh"

build_dir=build
trials=4000
parse_options detector-rows.sh "--build-dir build_dir DIR" "--trials trials N" -- "$@"
require_tools "$build_dir" tools/mc/rimu-mc
mc=$build_dir/tools/mc/rimu-mc

conditions=(
  "rest|"
  "manoeuvre 2|--manoeuvre 2"
  "manoeuvre 2, bias walk 2e-4|--manoeuvre 2 --bias-walk 2e-4"
  "manoeuvre 2, timing error 2 ms reported|--manoeuvre 2 --timing-error 2e-3"
  "manoeuvre 2, timing error 2 ms unreported|--manoeuvre 2 --timing-error 2e-3 --unreported-alignment"
)
cases=("1-2 3 50" "1-2 5 50" "1-4 3 50" "1 2 50" "1 10 3")
echo "condition,method,pair,fn,trials,horizon,isolated_pair_within_horizon,false_isolations,partial,latency_median,latency_p95"
for condition in "${conditions[@]}"; do
  label=${condition%%|*}
  read -r -a extra <<<"${condition#*|}"
  for c in "${cases[@]}"; do
    read -r pair fn horizon <<<"$c"
    "$mc" online --csv --method sequential --pair "$pair" --fn "$fn" --trials "$trials" --horizon "$horizon" \
      ${extra[@]+"${extra[@]}"} | tail -n +2 | sed "s/^/\"$label\",/"
  done
done
