#!/usr/bin/env bash
# Configures and builds one flavour of the tree:
#   daemon    build/           the release tree's rimud and what it links, nothing else: no
#                              tests or benchmarks configured (scripts/main.sh; GoogleTest and
#                              Google Benchmark need not be installed).
#   release   build/           g++, -O3: what ships; every test.
#   sanitize  build-sanitize/  g++, ASan + UBSan; every test.
#   fuzz      build-fuzz/      clang 14 with libFuzzer: only the target `fuzz_targets` (the fuzz
#                              executables and the libraries they test, built with
#                              -fsanitize=fuzzer-no-link,address,undefined; tests/fuzz/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
flavour=${1:-release}
jobs=$(nproc)
target=()
case "$flavour" in
  daemon)   dir=build;          flags=(-DCMAKE_BUILD_TYPE=Release -DRIMUD_BUILD_TESTS=OFF -DRIMUD_BUILD_BENCH=OFF)
            target=(--target rimud) ;;
  release)  dir=build;          flags=(-DCMAKE_BUILD_TYPE=Release -DRIMUD_BUILD_TESTS=ON -DRIMUD_BUILD_BENCH=ON) ;;
  # -g1: line tables only (sanitizer reports keep file:line), a good part of the CI budget less.
  sanitize) dir=build-sanitize; flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" -DRIMUD_SANITIZE=ON -DRIMUD_BUILD_TESTS=ON -DRIMUD_BUILD_BENCH=OFF) ;;
  fuzz)     dir=build-fuzz;     flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" -DCMAKE_CXX_COMPILER=clang++ -DRIMUD_FUZZ=ON -DRIMUD_BUILD_TESTS=ON -DRIMUD_BUILD_BENCH=OFF)
            target=(--target fuzz_targets) ;;
  *) echo "build.sh: unknown flavour '$flavour' (daemon|release|sanitize|fuzz)" >&2; exit 2 ;;
esac
# Precompiled headers (the tests', and the sanitizer flavour's libraries'): without these two
# ccache compiles every unit that uses one instead of caching it. CI has no ccache.
export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros}
cmake -S . -B "$dir" -G Ninja "${flags[@]}" >/dev/null
# fuzz: only the fuzz targets and what they link (the rest of the tree is the other flavours');
# daemon: only rimud.
cmake --build "$dir" -j "$jobs" "${target[@]}"
