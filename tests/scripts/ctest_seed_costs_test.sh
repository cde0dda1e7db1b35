#!/usr/bin/env bash
# scripts/ctest-seed-costs.py on a real CTest project that never ran: the test labelled as
# minutes-long and registered last must start first under ctest -j 2, one with a COST of its
# own is left to it, and a tree with cost data keeps it.
#
#   ctest_seed_costs_test.sh SEED_SCRIPT WORK_DIR
set -uo pipefail
seed=$1 work=$2
rm -rf "$work"
mkdir -p "$work/project"
cat >"$work/project/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(seed_probe NONE)
enable_testing()
foreach(i RANGE 1 4)
  add_test(NAME probe.quick${i} COMMAND sleep 0.2)
endforeach()
add_test(NAME probe.costed COMMAND true)
set_tests_properties(probe.costed PROPERTIES LABELS system COST 7)
add_test(NAME probe.long COMMAND sleep 0.5)
set_tests_properties(probe.long PROPERTIES LABELS "x;system")
CMAKE
cmake -S "$work/project" -B "$work/build" >"$work/cmake.log" 2>&1 || { cat "$work/cmake.log"; exit 1; }
fail=0
python3 "$seed" "$work/build" --labels system,stat --cost 100 >"$work/seed.log" 2>&1 || { cat "$work/seed.log"; exit 1; }
cost_file="$work/build/Testing/Temporary/CTestCostData.txt"
printf 'probe.long 0 100\n---\n' | cmp -s - "$cost_file" ||
  { echo "ctest_seed_costs_test: the cost file is not probe.long's guess alone:"; cat "$cost_file"; fail=1; } >&2
ctest --test-dir "$work/build" -j 2 >"$work/ctest.log" 2>&1 || { cat "$work/ctest.log"; exit 1; }
first=$(grep -m1 -oE 'Start +[0-9]+: [^ ]+' "$work/ctest.log" | awk '{ print $3 }')
[[ $first == probe.long ]] || { echo "ctest_seed_costs_test: '$first' started first, not probe.long" >&2; fail=1; }
# ctest has measured it now: a second seeding must leave that alone.
before=$(cat "$cost_file")
python3 "$seed" "$work/build" --labels system,stat >>"$work/seed.log" 2>&1 || { cat "$work/seed.log"; exit 1; }
[[ $(cat "$cost_file") == "$before" ]] || { echo "ctest_seed_costs_test: a tree's measured costs were replaced" >&2; fail=1; }
grep -q '^probe.long 1 0\.[0-9]' "$cost_file" || { echo "ctest_seed_costs_test: ctest did not replace the guess:"; cat "$cost_file"; fail=1; } >&2
exit $fail
