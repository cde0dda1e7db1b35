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

echo "seed,method,epochs,false_isolations"
cat "$out"/seed_*.csv | sort -n
cat "$out"/seed_*.csv | python3 -c '
import math, sys
epochs = events = 0
for line in sys.stdin:
    fields = line.strip().split(",")
    epochs += int(fields[2]); events += int(fields[3])

def cdf(k, n, p):  # P(X <= k), X ~ Binomial(n, p), summed in logs (k is small)
    return sum(math.exp(math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1)
                        + i * math.log(p) + (n - i) * math.log1p(-p)) for i in range(k + 1))

# One-sided Clopper-Pearson: the p at which k or fewer events have probability 0.05.
low, high = 0.0, 1.0
for _ in range(200):
    mid = (low + high) / 2
    low, high = (mid, high) if cdf(events, epochs, mid) > 0.05 else (low, mid)
verdict = "shown" if high <= 1e-7 else "not shown"
print(f"total: {events} false isolations in {epochs} healthy epochs ({sys.argv[1]} seeds x 8 streams); "
      f"95 % upper bound (Clopper-Pearson) {high:.3g} per epoch; goal <= 1e-07 per epoch: {verdict}")
' "$seeds"
