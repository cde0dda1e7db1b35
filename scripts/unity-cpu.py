#!/usr/bin/env python3
"""CPU seconds (user + sys) of compiling GoogleTest executables as unity batches against their
files one by one, on one configured tree (RIMUD_TEST_UNITY_BUILD ON): each batch's own compile
command (ccache stripped), then the same command with each of the batch's files as the input,
so flags and the precompiled header are the same on both sides; alternated per batch, so a
changing load falls on both (docs/performance.md, "CI time"). The precompiled header
(rimud_test_pch) must be built; nothing else need be.

    scripts/unity-cpu.py BUILD TARGET...
    e.g. scripts/unity-cpu.py build-sanitize candump_test daemon_test
"""
import glob
import os
import re
import resource
import subprocess
import sys

from ninja_compile import compile_command


def cpu_seconds(words, build):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = subprocess.run(words, cwd=build, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if result.returncode != 0:
        sys.exit(f"unity-cpu: the compile failed: {' '.join(words)}\n{result.stderr[-3000:]}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    build, targets = sys.argv[1], sys.argv[2:]
    total_batches = total_files = 0.0
    for target in targets:
        batches = sorted(glob.glob(f"{build}/tests/**/CMakeFiles/{target}.dir/Unity/unity_*_cxx.cxx", recursive=True))
        if not batches:
            sys.exit(f"unity-cpu: {target} has no unity batches in {build} (configured with RIMUD_TEST_UNITY_BUILD=ON?)")
        as_batches = one_by_one = 0.0
        files = 0
        for batch in batches:
            words = compile_command(build, os.path.relpath(batch, build) + ".o", "unity-cpu")
            source = words.index("-c") + 1
            as_batches += cpu_seconds(words, build)
            for path in re.findall(r'#include "([^"]+)"', open(batch, encoding="utf-8").read()):
                words[source] = path
                one_by_one += cpu_seconds(words, build)
                files += 1
        print(f"{target}: {files} files {one_by_one:.1f} CPU-s one by one, {len(batches)} batches "
              f"{as_batches:.1f} CPU-s ({100 * (as_batches - one_by_one) / one_by_one:+.0f} %)", flush=True)
        total_batches += as_batches
        total_files += one_by_one
    print(f"total: {total_files:.1f} CPU-s one by one, {total_batches:.1f} as batches "
          f"({100 * (total_batches - total_files) / total_files:+.1f} %)")


if __name__ == "__main__":
    main()
