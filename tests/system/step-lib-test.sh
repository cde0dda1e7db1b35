#!/bin/sh
# The guest step helpers, run on the host under the same busybox sh the guest has: every
# comparison passes on equal input, fails on different input, and fails when
# RIMUD_CORRUPT_EXPECTED=1 (what the system test's failure demonstration relies on).
#   busybox sh step-lib-test.sh STEP_LIB
set -u
STEP_NAME=libtest
. "$1"
trap - EXIT
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 2

passed=0; failed=0
expect() {  # expect WHAT PATTERN OUTPUT
  case "$3" in
    *$2*) passed=$((passed + 1)) ;;
    *) failed=$((failed + 1)); echo "FAILED: $1: wanted '$2' in: $3" ;;
  esac
}

printf '(1700000000.000001) vcan0 103##500112233\n(1700000000.000002) vcan0 101#R\nDROPCOUNT: dropped 1 CAN frame\n(1700000000.000003) vcan0 12345678#DEADBEEF\n' >a.log
printf '(1700000000.000001) can0 103##100112233\n(1700000000.000002) can0 101#R\n(1700000000.000003) can0 12345678#DEADBEEF\n' >b.log
printf '(1700000000.000001) can0 103##100112233\n(1700000000.000009) can0 101#R\n(1700000000.000003) can0 12345678#DEADBEEE\n' >c.log

expect "frames_of masks CANFD_FDF and skips non-frame lines" "103##100112233 101#R 12345678#DEADBEEF" "$(frames_of a.log | tr '\n' ' ')"
expect "stamped_frames_of keeps the time" "(1700000000.000002) 101#R" "$(stamped_frames_of a.log)"
expect "same frames pass" "RESULT libtest:same PASS 3 frames" "$(compare_frames same b.log a.log)"
expect "same stamps pass" "RESULT libtest:stamps PASS" "$(compare_stamped_frames stamps b.log a.log)"
expect "a changed byte fails" "RESULT libtest:changed FAIL expected 3 frames" "$(compare_frames changed b.log c.log)"
expect "a changed time fails" "RESULT libtest:late FAIL" "$(compare_stamped_frames late b.log c.log)"
expect "a missing frame fails" "RESULT libtest:short FAIL expected 3" "$(head -n 2 a.log >short.log; compare_frames short b.log short.log)"
expect "an empty capture fails" "RESULT libtest:empty FAIL" "$(: >empty.log; : >empty2.log; compare_frames empty empty2.log empty.log)"
expect "corrupt_expected makes equal frames fail" "RESULT libtest:corrupt FAIL" "$(RIMUD_CORRUPT_EXPECTED=1 compare_frames corrupt b.log a.log)"

printf 'status time=1 source=vcan0 state=up error=\nsummary source=vcan0 state=up frames=7 opens=2 error=vcan0: interface is down\n' >events.log
expect "expect_field pass" "RESULT libtest:opens PASS summary opens=2" "$(expect_field opens events.log summary opens 2)"
expect "expect_field fail" "RESULT libtest:frames FAIL summary frames=7, expected 8" "$(expect_field frames events.log summary frames 8)"
expect "expect_field missing key" "RESULT libtest:drops FAIL summary drops=<missing>" "$(expect_field drops events.log summary drops 0)"
expect "check fails with the command" "RESULT libtest:c FAIL x (failed: false)" "$(check c x -- false)"

printf 'one\ntwo\n' >lines
expect "wait_for predicate true" "yes" "$(wait_for 1 lines_at_least lines 2 && echo yes)"
expect "wait_for times out" "no" "$(wait_for 1 lines_at_least lines 3 || echo no)"
expect "matches_at_least" "yes" "$(matches_at_least events.log 'state=up' 2 && echo yes)"

echo "step-lib: $passed passed, $failed failed"
[ "$failed" = 0 ]
