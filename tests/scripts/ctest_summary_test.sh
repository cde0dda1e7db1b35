#!/usr/bin/env bash
# scripts/ctest-summary.sh on the output of a real ctest run: a small CTest project with a
# test that passes, one that fails, one that times out, a fixture whose setup fails (so its
# dependant is not run) and a skipped one. Every one that did not pass must be named with
# its status, and the slowest must come first. What a failed test printed that says why
# must come back under its name (its failure lines, or else its last lines), and nothing
# from a test that passed.
#
#   ctest_summary_test.sh SUMMARY_SCRIPT WORK_DIR
set -uo pipefail
summary=$1 work=$2
rm -rf "$work"
mkdir -p "$work/project"
cat >"$work/project/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(summary_probe NONE)
enable_testing()
add_test(NAME probe.passes COMMAND sh -c "echo 'RESULT step:fine FAIL not really'")
add_test(NAME probe.fails COMMAND sh -c "echo 'RESULT step:ok PASS'; echo 'RESULT step:check FAIL 3 != 4'; echo more; exit 1")
add_test(NAME probe.quietly_fails COMMAND sh -c "for i in 1 2 3 4 5 6 7 8 9; do echo line $i; done; exit 1")
add_test(NAME probe.hangs COMMAND sleep 30)
set_tests_properties(probe.hangs PROPERTIES TIMEOUT 2)
add_test(NAME probe.setup COMMAND false)
set_tests_properties(probe.setup PROPERTIES FIXTURES_SETUP probe_fixture)
add_test(NAME probe.needs_setup COMMAND true)
set_tests_properties(probe.needs_setup PROPERTIES FIXTURES_REQUIRED probe_fixture)
add_test(NAME probe.skips COMMAND sh -c "echo '[  SKIPPED ] no root'")
set_tests_properties(probe.skips PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
CMAKE
cmake -S "$work/project" -B "$work/build" >"$work/cmake.log" 2>&1 || { cat "$work/cmake.log"; exit 1; }
ctest --test-dir "$work/build" -j 2 --output-on-failure >"$work/ctest.log" 2>&1
if [[ $? == 0 ]]; then
  echo "ctest_summary_test: the probe project's ctest passed; it must fail" >&2
  exit 1
fi
bash "$summary" "$work/ctest.log" 3 >"$work/summary.txt" || { echo "ctest-summary.sh failed" >&2; exit 1; }

fail=0
for line in "said probe.fails: RESULT step:check FAIL 3 != 4" "said probe.quietly_fails: line 6" \
            "said probe.quietly_fails: line 9" "not-passed probe.quietly_fails (Failed)" \
            "not-passed probe.fails (Failed)" "not-passed probe.hangs (Timeout)" \
            "not-passed probe.setup (Failed)" "not-passed probe.needs_setup (Not Run)" \
            "not-passed probe.skips (Skipped)"; do
  grep -qxF "$line" "$work/summary.txt" || { echo "ctest_summary_test: no line '$line'" >&2; fail=1; }
done
grep -q 'probe.passes' <(grep '^not-passed' "$work/summary.txt") && { echo "ctest_summary_test: a passing test is listed" >&2; fail=1; }
said=$(grep -c '^said ' "$work/summary.txt")
[[ $said == 5 ]] || { echo "ctest_summary_test: $said said lines, not 5 (1 of probe.fails, the last 4 of probe.quietly_fails)" >&2; fail=1; }
slowest=$(grep -c '^slowest ' "$work/summary.txt")
[[ $slowest == 3 ]] || { echo "ctest_summary_test: $slowest slowest lines, not 3" >&2; fail=1; }
# The timeout (2 s) outlasts every other probe.
grep -m1 '^slowest ' "$work/summary.txt" | grep -qE '^slowest [0-9.]+ probe\.hangs$' ||
  { echo "ctest_summary_test: the slowest is not probe.hangs" >&2; fail=1; }
((fail)) && { echo "--- summary:"; cat "$work/summary.txt"; echo "--- ctest:"; cat "$work/ctest.log"; } >&2
exit $fail
