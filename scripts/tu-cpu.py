#!/usr/bin/env python3
"""CPU seconds (user + sys) of compiling single translation units of a configured build tree,
the median of N runs each: a measure that holds on a loaded machine, where wall times do not
(docs/performance.md, "CI time"). The compile command is ninja's own for the object (ccache
stripped, so the compiler really runs); its prerequisites (a precompiled header) must be built.

    scripts/tu-cpu.py BUILD OBJECT... [--runs N] [--syntax-only] [--flag=FLAG]...

--syntax-only times the front end alone (-fsyntax-only): all a precompiled header changes.
--flag=FLAG appends FLAG to the command (the last -O wins, so --flag=-O1 times the unit at
-O1 without reconfiguring; not for a unit that uses a precompiled header, which GCC takes
only with the options it was made with).
    e.g. scripts/tu-cpu.py build-sanitize daemon/CMakeFiles/rimu_daemon_config.dir/config/config_render.cpp.o
"""
import argparse
import os
import statistics
import subprocess

from ninja_compile import compile_command


def cpu_seconds(words, build):
    before = os.times()
    subprocess.run(words, check=True, cwd=build)
    after = os.times()
    return (after.children_user - before.children_user) + (after.children_system - before.children_system)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build")
    parser.add_argument("objects", nargs="+")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--syntax-only", action="store_true")
    parser.add_argument("--flag", action="append", default=[])
    args = parser.parse_args()
    build = os.path.abspath(args.build)
    total = 0.0
    for obj in args.objects:
        words = compile_command(build, obj, "tu-cpu") + args.flag + (["-fsyntax-only"] if args.syntax_only else [])
        runs = [cpu_seconds(words, build) for _ in range(args.runs)]
        median = statistics.median(runs)
        total += median
        print(f"{median:7.2f} s  {obj}  (runs: {' '.join(f'{r:.2f}' for r in runs)})", flush=True)
    print(f"{total:7.2f} s  total of the medians, {len(args.objects)} unit(s)")


if __name__ == "__main__":
    main()
