#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs every test: the release build, then the same
# tests under AddressSanitizer + UndefinedBehaviorSanitizer, then every libFuzzer target for a
# bounded time (tests/fuzz, label `fuzz`). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# One download of the system-test guest packages serves both build trees.
export RIMUD_GUEST_CACHE="$PWD/build-guest-cache"

status=0
for flavour in release sanitize; do
  echo "=== rimud tests: $flavour build"
  bash scripts/build.sh "$flavour"
  dir=build; [[ $flavour == sanitize ]] && dir=build-sanitize
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  if ! ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" --timeout 600; then
    status=1
  fi
done

# Each fuzz target runs RIMUD_FUZZ_SECONDS (20 s) over its corpus; a crash or a broken
# invariant fails its CTest entry and leaves the input in build-fuzz/tests/fuzz/artifacts/.
echo "=== rimud tests: fuzz build"
bash scripts/build.sh fuzz
if ! ctest --test-dir build-fuzz --output-on-failure -L '^fuzz$' -j "$(nproc)" --timeout 600; then
  status=1
fi
exit $status
