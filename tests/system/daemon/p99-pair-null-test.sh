#!/usr/bin/env bash
# p99-pair-null.py on rounds whose bound is worked by hand: null ln(B/A) +-0.1, +-0.2 (mean
# 0, sd 0.1826), t99 with 3 degrees of freedom 4.541, so exp(4.541 x 0.1826 x sqrt(1.25)) =
# 2.53; a slow-b round at 3.0 is over it, a slow-a round whose B/A is 0.5 (slow/tmpfs 2.0) is
# not; a waits-a round whose B/A is 0.1 (slow/tmpfs 10) is caught. At 0.1 % false failures, t
# 10.21: exp(10.21 x 0.1826 x sqrt(1.25)) = 8.04. And a malformed line is refused, naming the
# file and line.
set -u
script=${1:?p99-pair-null.py}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
python3 -c 'import math; print("\n".join(f"null {math.exp(x):.6f}" for x in (0.1, -0.1, 0.2, -0.2)))' >"$work/null"
printf 'slow-b 3.0\nslow-a 0.5\nwaits-a 0.1\n' >"$work/slow"
out=$(python3 "$script" "$work/null" "$work/slow") || { echo "FAIL: exit $?: $out"; exit 1; }
echo "$out"
ok=1
grep -q 'null rounds 4:' <<<"$out" || { echo "FAIL: not 4 null rounds (the two files pooled)"; ok=0; }
grep -q "bound at 1 % false failures: 2.53$" <<<"$out" || { echo "FAIL: bound not 2.53"; ok=0; }
grep -q 'slow/tmpfs 3.00 (slow-b), 2.00 (slow-a)' <<<"$out" || { echo "FAIL: slow-a not inverted"; ok=0; }
grep -q "slow-a's A/B bound at 1 % false failures: 2.53$" <<<"$out" || { echo "FAIL: slow-a's bound not 2.53"; ok=0; }
grep -q 'slow rounds over their bound: 1 of 2' <<<"$out" || { echo "FAIL: not 1 of 2 over the bound"; ok=0; }
grep -q 'waits rounds over their bound: 1 of 1' <<<"$out" || { echo "FAIL: the waits round not caught"; ok=0; }
out=$(python3 "$script" --false-failure 0.001 "$work/null") || { echo "FAIL: --false-failure 0.001: exit $?"; ok=0; }
grep -q "bound at 0.1 % false failures: 8.04$" <<<"$out" || { echo "FAIL: the 0.1 % bound not 8.04: $out"; ok=0; }
printf 'null 1.0\nfast 2.0\n' >"$work/bad"
if err=$(python3 "$script" "$work/bad" 2>&1); then echo "FAIL: a malformed line was accepted"; ok=0; fi
grep -q "bad:2: not" <<<"$err" || { echo "FAIL: the error does not name the line: $err"; ok=0; }
[[ $ok == 1 ]] && echo PASS
[[ $ok == 1 ]]
