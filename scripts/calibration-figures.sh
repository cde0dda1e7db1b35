#!/usr/bin/env bash
# rimu-cal's figures for docs/calibration.md: the Allan deviation of a rimu-sim log of known
# noise (tests/cal/static_known_noise.toml) and of the static first seconds of the EuRoC
# flights (../shared/real-data/imu), as the printed reports (.txt) and PNGs under
# docs/figures/calibration_*. docs/calibration.md quotes these files.
#
#   bash scripts/calibration-figures.sh [--build-dir DIR] [--real-data DIR]
set -euo pipefail
source "$(dirname "$0")/tool-preamble.sh"

build_dir=build
real_data=../shared/real-data/imu
parse_options calibration-figures.sh "--build-dir build_dir DIR" "--real-data real_data DIR" -- "$@"
require_tools "$build_dir" tools/cal/rimu-cal tools/sim/rimu-sim
cal=$build_dir/tools/cal/rimu-cal
sim=$build_dir/tools/sim/rimu-sim
figures=docs/figures
mkdir -p "$figures"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Five minutes at rest, sigma and bias walk known per node (the test's scenario and seed).
"$sim" tests/cal/static_known_noise.toml -o "$work/static.log" --truth "$work/truth.json"
"$cal" "$work/static.log" --plot "$figures/calibration_sim.png" | sed "s|$work/||" >"$figures/calibration_sim.txt"

# EuRoC V1_03: at rest for its first 3 s (motion starts at about 3 s).
"$cal" "$real_data/euroc_V1_03_difficult_fxyz.csv" --duration-s 3 --plot "$figures/calibration_euroc_v1_03.png" |
  sed "s|$real_data/||" >"$figures/calibration_euroc_v1_03.txt"
# EuRoC MH_03: never at rest in its first seconds (carried); 10-13 s is its quietest stretch,
# on the ground with the rotors turning: what a vibrating "static" record looks like.
"$cal" "$real_data/euroc_MH_03_medium_fxyz.csv" --start-s 10 --duration-s 3 \
  --plot "$figures/calibration_euroc_mh_03.png" | sed "s|$real_data/||" >"$figures/calibration_euroc_mh_03.txt"
echo "calibration-figures.sh: wrote $figures/calibration_{sim,euroc_v1_03,euroc_mh_03}.{txt,png}"
