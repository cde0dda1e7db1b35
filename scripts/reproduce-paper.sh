#!/usr/bin/env bash
# Regenerates the reproduction of the seed paper in one go: the CSVs and plots under
# docs/figures/ and docs/reproduction.md, all from rimu-mc's `--paper` preset.
#
#   bash scripts/reproduce-paper.sh [--build-dir DIR] [--out-dir DIR] [--skip-plots]
#
# --build-dir: where rimu-mc is (built there if missing; default build/, the release build).
# --out-dir:   where the CSVs, plots and reproduction.md go (default docs/ and docs/figures/).
# --skip-plots: data and document only (for timing the computation without gnuplot).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build
out_dir=docs
plots=1
while (($#)); do
  case "$1" in
    --build-dir) build_dir=${2:?--build-dir needs a directory}; shift 2 ;;
    --out-dir) out_dir=${2:?--out-dir needs a directory}; shift 2 ;;
    --skip-plots) plots=0; shift ;;
    *) echo "reproduce-paper.sh: unknown argument '$1' (--build-dir DIR, --out-dir DIR, --skip-plots)" >&2; exit 2 ;;
  esac
done

mc=$build_dir/tools/mc/rimu-mc
if [[ ! -x $mc ]]; then
  [[ -f $build_dir/build.ninja ]] || cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" --target rimu-mc
fi

figures=$out_dir/figures
mkdir -p "$figures"
# The paper's own trial counts: 10,000 per pair for the tables, 1,000 per F/N for the figures.
"$mc" table2 --paper --csv >"$figures/table2.csv"
"$mc" table3 --paper --csv >"$figures/table3.csv"
for pair in 1-2 1-4 1-7 1; do
  "$mc" sweep --paper --pair "$pair" --fn 1:10 --csv >"$figures/sweep_$pair.csv"
done
"$mc" false-alarm --paper --csv >"$figures/false_alarm.csv"
"$mc" paper-quotes >"$figures/paper_quotes.csv"

if ((plots)); then
  gnuplot -e "dir='$figures'" tools/mc/figures.gp
fi

"$mc" report --template tools/mc/reproduction.md.in >"$out_dir/reproduction.md.tmp"
mv "$out_dir/reproduction.md.tmp" "$out_dir/reproduction.md"
echo "reproduce-paper.sh: wrote $figures/*.csv$( ((plots)) && echo ', *.png') and $out_dir/reproduction.md"
