#!/usr/bin/env bash
# Configures and builds one flavour of the tree: `release` (build/), `sanitize` (build-sanitize/)
# or `fuzz` (build-fuzz/: clang, libFuzzer targets only; tests/fuzz/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
flavour=${1:-release}
jobs=$(nproc)
case "$flavour" in
  release)  dir=build;          flags=(-DCMAKE_BUILD_TYPE=Release) ;;
  sanitize) dir=build-sanitize; flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DRIMUD_SANITIZE=ON -DRIMUD_BUILD_BENCH=OFF) ;;
  fuzz)     dir=build-fuzz;     flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DRIMUD_FUZZ=ON -DRIMUD_BUILD_BENCH=OFF) ;;
  *) echo "build.sh: unknown flavour '$flavour' (release|sanitize|fuzz)" >&2; exit 2 ;;
esac
cmake -S . -B "$dir" -G Ninja "${flags[@]}" >/dev/null
if [[ $flavour == fuzz ]]; then
  # Only the fuzz targets: the rest of the tree is tested by the other two flavours.
  cmake --build "$dir" -j "$jobs" --target fuzz_targets
else
  cmake --build "$dir" -j "$jobs"
fi
