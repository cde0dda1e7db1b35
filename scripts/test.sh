#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs every test: first the format check
# (scripts/check-format.sh), then the scripts/build.sh flavours:
#   release   g++: every test, the fuzz corpus replays (label fuzz-replay) among them;
#   sanitize  g++, ASan + UBSan: every test again, but those that only compare text or package
#             the tree (man, completion, python, package), the real flights and the corpus
#             replays (the fuzz flavour replays them under ASan + UBSan);
#   fuzz      clang + libFuzzer, only the fuzz targets and what they link (a fraction of a
#             full build, made in the background beside the ctest phases, below): each target
#             for RIMUD_FUZZ_SECONDS (20 s) over its corpus (label fuzz) and every committed
#             input once (fuzz-replay).
# Ends with the summary, often the only part of a CI log that comes back: each phase's wall
# time (docs/performance.md, "CI time"), each ctest phase's slowest 3 tests, and last every
# test of every ctest phase that did not pass, by name, with the lines of its output that say
# why (scripts/ctest-summary.sh; at most 40 in all). Exits
# non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# One download of the system-test guest packages serves both build trees.
export RIMUD_GUEST_CACHE="$PWD/build-guest-cache"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

status=0
times=()
slowest=()
not_passed=()
said=()
# timed NAME COMMAND...: runs it and records its wall time; a failure fails the run at the end.
timed() {
  local name=$1 start=$SECONDS rc=0
  shift
  echo "=== rimud tests: $name"
  "$@" || rc=$?
  times+=("$(printf '%-16s %5d s' "$name" $((SECONDS - start)))$([[ $rc == 0 ]] || echo "  (failed, status $rc)")")
  [[ $rc == 0 ]]
}
# CTest counts a GoogleTest skip (gtest_discover_tests' SKIP_REGULAR_EXPRESSION "[  SKIPPED ]")
# as "not run" and still exits 0, so a run as a non-root user would pass without the tests
# that need root (a second user, useradd): any skip fails the run, naming the tests.
# The phase's slowest tests and those that did not pass go to the closing summary.
run_ctest() {
  local log rc=0 skipped kind rest
  log=$(mktemp)
  # A clean tree has no cost data: the minutes-long tests (these labels) start first anyway.
  python3 scripts/ctest-seed-costs.py "$1" --labels system,stat
  ctest --test-dir "$1" --output-on-failure -j "$(nproc)" --timeout 600 "${@:2}" | tee "$log" || rc=$?
  skipped=$(grep -E '^[[:space:]]+[0-9]+ - .+ \(Skipped\)$' "$log" || true)
  while read -r kind rest; do
    case $kind in
      slowest) slowest+=("$(printf '%-16s %7s s  %s' "$phase" "${rest%% *}" "${rest#* }")") ;;
      not-passed) not_passed+=("$(printf '%-16s %s' "$phase" "$rest")") ;;
      said) said+=("$(printf '%-16s %s' "$phase" "$rest")") ;;
    esac
  done < <(bash scripts/ctest-summary.sh "$log" 3)
  # A run that failed with no test named (ctest's own error, a crash, a kill) says so.
  if [[ $rc != 0 ]] && ! grep -q "^$phase " <(printf '%s\n' "${not_passed[@]}"); then
    not_passed+=("$(printf '%-16s %s' "$phase" "(ctest exited with status $rc and named no test: see the log above)")")
  fi
  rm -f "$log"
  if [[ -n $skipped ]]; then
    echo "rimud tests: $(wc -l <<<"$skipped") test(s) skipped in $1, which fails the run; they need root" \
      "(each one's reason is in $1/Testing/Temporary/LastTest.log): run as root, e.g. sudo bash scripts/test.sh" >&2
    echo "$skipped" >&2
    [[ $rc != 0 ]] || rc=1
  fi
  return $rc
}

# The cheapest check first: a tree clang-format would change fails here in seconds.
timed "format" bash scripts/check-format.sh || status=1

# The fuzz tree builds in the background from the end of the release build on, at the lowest
# CPU and I/O priority: it takes the core the release and sanitize ctests leave idle (their
# RUN_SERIAL guests, their last tests), and next to anything else it gets ~1.5 % of a core
# (nice 19 against 0), so the foreground phases keep their time and the guests their real
# time (docs/performance.md, "CI time"). Its `fuzz build` phase is the wait for it.
fuzz_log=$(mktemp)
fuzz_pid=
start_fuzz_build() {
  (
    start=$SECONDS rc=0
    nice -n 19 ionice -c 3 bash scripts/build.sh fuzz || rc=$?
    echo "rimud tests: the fuzz build took $((SECONDS - start)) s in the background"
    exit $rc
  ) >"$fuzz_log" 2>&1 &
  fuzz_pid=$!
}
# Prints the background build's log and returns its status.
wait_fuzz_build() {
  local rc=0
  wait "$fuzz_pid" || rc=$?
  cat "$fuzz_log"
  rm -f "$fuzz_log"
  return $rc
}

for flavour in release sanitize fuzz; do
  dir=build
  [[ $flavour == sanitize ]] && dir=build-sanitize
  [[ $flavour == fuzz ]] && dir=build-fuzz
  # A tree that did not build has nothing to test.
  if [[ $flavour == fuzz ]]; then
    timed "$flavour build" wait_fuzz_build || { status=1; continue; }
  else
    timed "$flavour build" bash scripts/build.sh "$flavour" || { status=1; [[ -n $fuzz_pid ]] || start_fuzz_build; continue; }
  fi
  [[ -n $fuzz_pid ]] || start_fuzz_build
  if [[ $flavour == fuzz ]]; then
    # A crash or a broken invariant fails its entry and leaves the input in
    # build-fuzz/tests/fuzz/artifacts/.
    phase="fuzz ctest"
    timed "$phase" run_ctest "$dir" -L '^fuzz(-replay)?$' || status=1
  else
    # pending-detector: real-flight scenarios with their true expectation that rimud does not
    # meet yet (issue 14; tests/scenarios/scenarios.cmake lists them); stat-pending: the online
    # targets of issue 15 not met yet (tests/stat/online_targets.csv): off until the detector lands.
    phase="$flavour ctest"
    timed "$phase" run_ctest "$dir" -LE '^(pending-detector|stat-pending)$' || status=1
  fi
done

echo "=== rimud tests: phase times"
printf '%s\n' "${times[@]}"
echo "=== rimud tests: slowest tests of each ctest phase"
((${#slowest[@]})) && printf '%s\n' "${slowest[@]}"
echo "=== rimud tests: tests that did not pass: ${#not_passed[@]}"
((${#not_passed[@]})) && printf '%s\n' "${not_passed[@]}"
if ((${#said[@]})); then
  echo "=== rimud tests: what they printed that says why (first 40 lines)"
  printf '%s\n' "${said[@]:0:40}"
fi
exit $status
