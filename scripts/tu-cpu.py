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
import shlex
import statistics
import subprocess
import sys


def compile_command(build, obj):
    out = subprocess.run(["ninja", "-C", build, "-t", "commands", obj], check=True,
                         capture_output=True, text=True).stdout.strip().splitlines()
    if not out:
        sys.exit(f"tu-cpu: ninja knows no command for {obj}")
    words = shlex.split(out[-1])
    if words and os.path.basename(words[0]) == "ccache":
        words = words[1:]
    # Compile to a scratch object, so the tree's own object (and ninja's view of it) stays.
    i = words.index("-o")
    # One per process, so that two measurements can run side by side in one tree.
    words[i + 1] = os.path.join(build, f"tu-cpu-scratch-{os.getpid()}.o")
    for flag in ("-MD", "-MMD"):
        if flag in words:
            words.remove(flag)
    if "-MF" in words:
        j = words.index("-MF")
        del words[j:j + 2]
    if "-MT" in words:
        j = words.index("-MT")
        del words[j:j + 2]
    return words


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
        words = compile_command(build, obj) + args.flag + (["-fsyntax-only"] if args.syntax_only else [])
        runs = [cpu_seconds(words, build) for _ in range(args.runs)]
        median = statistics.median(runs)
        total += median
        print(f"{median:7.2f} s  {obj}  (runs: {' '.join(f'{r:.2f}' for r in runs)})", flush=True)
    print(f"{total:7.2f} s  total of the medians, {len(args.objects)} unit(s)")


if __name__ == "__main__":
    main()
