#!/usr/bin/env python3
"""Where a build's time went, from ninja's own log (BUILD/.ninja_log): per folder, the seconds
spent compiling and linking, and the slowest compile units. Each step's time is its wall time
as ninja saw it, so on a loaded machine the figures stretch together; the shares still say
where the time goes. Only the last build of each output counts (a rebuild replaces it).

    scripts/build-time-report.py BUILD/.ninja_log [--top N]
"""
import argparse
import collections
import os
import sys


def read_log(path):
    build_dir = os.path.dirname(os.path.abspath(path)) + "/"
    steps = {}
    with open(path, encoding="utf-8") as log:
        header = log.readline()
        if not header.startswith("# ninja log"):
            sys.exit(f"build-time-report: {path} is not a ninja log (first line {header.strip()!r})")
        for number, line in enumerate(log, start=2):
            fields = line.rstrip("\n").split("\t")
            if len(fields) != 5:
                sys.exit(f"build-time-report: {path}:{number}: expected 5 tab-separated fields, got {len(fields)}")
            start_ms, end_ms, _, output, _ = fields
            # Custom commands' outputs are logged with absolute paths.
            if output.startswith(build_dir):
                output = output[len(build_dir):]
            steps[output] = (int(end_ms) - int(start_ms)) / 1000.0
    return steps


def folder_of(output):
    parts = output.split("/")
    # tests/fdi/CMakeFiles/x.dir/y.cpp.o -> tests/fdi; daemon/rimud -> daemon
    for i, part in enumerate(parts):
        if part == "CMakeFiles":
            return "/".join(parts[:i]) or "."
    return "/".join(parts[:-1]) or "."


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("log")
    parser.add_argument("--top", type=int, default=10)
    args = parser.parse_args()
    steps = read_log(args.log)
    totals = collections.defaultdict(lambda: [0.0, 0.0, 0, 0])  # compile s, link s, units, links
    compiles = []
    for output, seconds in steps.items():
        folder = folder_of(output)
        if output.endswith(".o") or output.endswith(".gch"):
            totals[folder][0] += seconds
            totals[folder][2] += 1
            compiles.append((seconds, output))
        elif not output.endswith(".ninja") and "CMakeFiles" not in output.split("/")[-1]:
            totals[folder][1] += seconds
            totals[folder][3] += 1
    all_compile = sum(t[0] for t in totals.values())
    all_link = sum(t[1] for t in totals.values())
    print(f"{'folder':<28} {'compile s':>10} {'units':>6} {'link s':>8} {'links':>6} {'share':>6}")
    for folder, (c, l, units, links) in sorted(totals.items(), key=lambda kv: -(kv[1][0] + kv[1][1])):
        share = 100.0 * (c + l) / max(all_compile + all_link, 1e-9)
        print(f"{folder:<28} {c:10.1f} {units:6d} {l:8.1f} {links:6d} {share:5.1f}%")
    print(f"{'total':<28} {all_compile:10.1f} {sum(t[2] for t in totals.values()):6d} {all_link:8.1f} "
          f"{sum(t[3] for t in totals.values()):6d}")
    print(f"\nslowest {args.top} compile units:")
    for seconds, output in sorted(compiles, reverse=True)[: args.top]:
        print(f"{seconds:8.1f} s  {output}")


if __name__ == "__main__":
    main()
