#!/usr/bin/env bash
# Measures the online health engine (issue "fdi/: the online health engine") with
# `rimu-mc online`: the target cases, the fault-free run, and isolation rate and latency
# against F/N for epsa, modified-epsa (both with 3-of-5 persistence) and sequential, as
# CSVs and gnuplot PNGs under docs/figures/online_*. docs/fdi.md quotes these files.
#
#   bash scripts/online-figures.sh [--build-dir DIR] [--healthy-epochs N]
set -euo pipefail
source "$(dirname "$0")/tool-preamble.sh"

build_dir=build
healthy_epochs=10000000
parse_options online-figures.sh "--build-dir build_dir DIR" "--healthy-epochs healthy_epochs N" -- "$@"
require_tools "$build_dir" tools/mc/rimu-mc
mc=$build_dir/tools/mc/rimu-mc
figures=docs/figures
mkdir -p "$figures"

# The targets, 2,000 trials each.
{
  "$mc" online --csv --pair 1-2 --fn 3 --trials 2000 --horizon 50
  "$mc" online --csv --pair 1-2 --fn 5 --trials 2000 --horizon 50 | tail -n +2
  "$mc" online --csv --pair 1-4 --fn 3 --trials 2000 --horizon 50 | tail -n +2
  "$mc" online --csv --pair 1 --fn 2 --trials 2000 --horizon 50 | tail -n +2
  "$mc" online --csv --pair 1 --fn 10 --trials 2000 --horizon 3 | tail -n +2
} >"$figures/online_targets.csv"

# Within 2 epochs a 3-of-5 persistence cannot latch at all (three namings take three epochs),
# so the 2-epoch row also gives epsa and modified-epsa with 2 of 2, the strictest rule that can
# latch in 2 epochs (1 of 1 latches healthy sensors in a few per cent of epochs), and what it
# costs on fault-free data.
{
  "$mc" online --csv --pair 1 --fn 10 --trials 2000 --horizon 2 --method epsa --persistence 2/2
  "$mc" online --csv --pair 1 --fn 10 --trials 2000 --horizon 2 --method modified-epsa --persistence 2/2 | tail -n +2
} >"$figures/online_two_epochs.csv"
{
  "$mc" online --csv --healthy --epochs 100000 --method epsa --persistence 2/2
  "$mc" online --csv --healthy --epochs 100000 --method modified-epsa --persistence 2/2 | tail -n +2
} >"$figures/online_two_epochs_healthy.csv"

"$mc" online --csv --healthy --epochs "$healthy_epochs" >"$figures/online_healthy.csv"

for pair in 1-2 1-4 1; do
  out=$figures/online_sweep_$pair.csv
  first=1
  for fn in 1 1.5 2 2.5 3 3.5 4 5 6 8 10; do
    if ((first)); then
      "$mc" online --csv --pair "$pair" --fn "$fn" --trials 500 --horizon 50 >"$out"
      first=0
    else
      "$mc" online --csv --pair "$pair" --fn "$fn" --trials 500 --horizon 50 | tail -n +2 >>"$out"
    fi
  done
done

# One file per method and case, so gnuplot draws each curve as one unbroken line.
for pair in 1-2 1-4 1; do
  for method in epsa modified-epsa sequential; do
    awk -F, -v m="$method" 'NR == 1 || $1 == m' "$figures/online_sweep_$pair.csv" >"$figures/online_sweep_${pair}_$method.csv"
  done
done
gnuplot -e "dir='$figures'" tools/mc/online.gp
echo "online-figures.sh: wrote $figures/online_*.csv and $figures/online_*.png"
