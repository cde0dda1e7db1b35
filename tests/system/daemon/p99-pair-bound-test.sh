#!/usr/bin/env bash
# The bounds system_power_cut's 30-slow-disk judges by are the ones p99-pair-null.py derives
# at 0.1 % false failures from the pooled null rounds kept in p99-pair-rounds/: a step whose
# constants drifted from its data, or data added without the bounds redone, fails here.
#   p99-pair-bound-test.sh P99_PAIR_NULL_PY STEP ROUNDS_DIR
set -u
script=${1:?p99-pair-null.py} step=${2:?30-slow-disk.sh} rounds=${3:?p99-pair-rounds}
out=$(python3 "$script" --false-failure 0.001 "$rounds"/*.ratios) || { echo "FAIL: p99-pair-null.py: $out"; exit 1; }
echo "$out"
derived_b=$(sed -n "s/.*slow-b's B\/A bound at 0.1 % false failures: \([0-9.]*\)$/\1/p" <<<"$out")
derived_a=$(sed -n "s/^slow-a's A\/B bound at 0.1 % false failures: \([0-9.]*\)$/\1/p" <<<"$out")
step_b=$(sed -n 's/^P99_BOUND_B=\([0-9.]*\)$/\1/p' "$step")
step_a=$(sed -n 's/^P99_BOUND_A=\([0-9.]*\)$/\1/p' "$step")
ok=1
[[ -n $derived_a && $derived_a == "$step_a" ]] || { echo "FAIL: P99_BOUND_A in $step is '$step_a', the rounds give '$derived_a'"; ok=0; }
[[ -n $derived_b && $derived_b == "$step_b" ]] || { echo "FAIL: P99_BOUND_B in $step is '$step_b', the rounds give '$derived_b'"; ok=0; }
grep -q 'waits rounds over their bound: \([0-9]*\) of \1 ' <<<"$out" || { echo "FAIL: a kept negative-control round within the bound"; ok=0; }
[[ $ok == 1 ]] && echo PASS
[[ $ok == 1 ]]
