#!/usr/bin/env bash
# The false-isolation claim of docs/fdi.md section 4 (issue 15 item 2): fault-free epochs of
# the sequential detector, `rimu-mc online --healthy`, from independent streams (each seed runs
# rimu-mc's 8 streams; seeds 1..K, none of them the CI guard's default seed), the seeds in
# parallel under nice, and the rate's one-sided 95 % Clopper-Pearson upper bound (3.0 / N for
# no event). Prints one CSV line per seed, then the total and the bound.
#
#   bash scripts/false-isolation-bound.sh [--build-dir DIR] [--epochs N] [--seeds K] [--jobs J]
#                                         [-- RIMU-MC-ONLINE-OPTIONS...]
#
# --epochs: healthy epochs in all (default 30000000, which bounds a clean run below 1e-7);
# --seeds:  independent seeds the epochs are split over (default 6); --jobs: how many run at
# once (default: every core). Options after -- go to every `rimu-mc online` (e.g. --manoeuvre 2
# --timing-error 2e-3). The CI form is the CTest stat.online.healthy_* at 10^6 epochs.
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build
epochs=30000000
seeds=6
jobs=$(nproc)
extra=()
while (($#)); do
  case "$1" in
    --build-dir) build_dir=${2:?--build-dir needs a directory}; shift 2 ;;
    --epochs) epochs=${2:?--epochs needs a number}; shift 2 ;;
    --seeds) seeds=${2:?--seeds needs a number}; shift 2 ;;
    --jobs) jobs=${2:?--jobs needs a number}; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "false-isolation-bound.sh: unknown argument '$1' (--build-dir DIR, --epochs N, --seeds K, --jobs J, -- OPTIONS)" >&2
       exit 2 ;;
  esac
done
for n in "$epochs" "$seeds" "$jobs"; do
  [[ $n =~ ^[1-9][0-9]*$ ]] || { echo "false-isolation-bound.sh: '$n' is not a positive whole number" >&2; exit 2; }
done
((seeds <= epochs)) || { echo "false-isolation-bound.sh: --seeds $seeds exceeds --epochs $epochs" >&2; exit 2; }

mc=$build_dir/tools/mc/rimu-mc
[[ -x $mc ]] || cmake --build "$build_dir" --target rimu-mc

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Seed s gets an equal share of the epochs, the first ones one more for the remainder; at most
# --jobs seeds run at once, and any seed's failure fails the whole.
run_seed() {
  nice -n 10 "$mc" online --healthy --method sequential --csv --threads 1 --seed "$1" --epochs "$2" \
    ${extra[@]+"${extra[@]}"} >"$out/seed_$1.raw"
  tail -n +2 "$out/seed_$1.raw" | sed "s/^/$1,/" >"$out/seed_$1.csv"
}
running=0
failed=0
for ((s = 1; s <= seeds; s++)); do
  if ((running >= jobs)); then
    wait -n || failed=1
    running=$((running - 1))
  fi
  run_seed "$s" $((epochs / seeds + (s <= epochs % seeds ? 1 : 0))) &
  running=$((running + 1))
done
while ((running > 0)); do
  wait -n || failed=1
  running=$((running - 1))
done
((failed == 0)) || { echo "false-isolation-bound.sh: a rimu-mc run failed (its message is above)" >&2; exit 1; }

echo "seed,method,epochs,false_isolations,out_of_spec_isolations"
cat "$out"/seed_*.csv | sort -n
read -r events total < <(cat "$out"/seed_*.csv | awk -F, '{ e += $4; n += $3 } END { print e, n }')
bound=$(python3 scripts/clopper_pearson.py "$events" "$total")
verdict=$(awk -v b="$bound" 'BEGIN { print (b <= 1e-7 ? "shown" : "not shown") }')
echo "# total: $events false isolations in $total healthy epochs ($seeds seeds x 8 streams); 95 % upper bound" \
  "(Clopper-Pearson) $bound per epoch; goal <= 1e-07 per epoch: $verdict"
