#!/usr/bin/env python3
"""Estimates the wall time of `ctest -j JOBS` on a build tree that has never run its tests (CI's
clean clone), from each test's own duration in some earlier run: replays CTest 3.25's
scheduler (docs/performance.md, "CI time") without running anything.

The order is CTest's for a tree without cost data: fixture setups and DEPENDS first, deepest
first, then within each level by COST (the property, or scripts/ctest-seed-costs.py's guess for
the labels given), ties in registration order. A test starts when a slot is free, its
dependencies are done, no RESOURCE_LOCK it names is held and, for RUN_SERIAL, nothing else
runs (and nothing starts beside it). Durations come from a CTestCostData.txt (an earlier run's,
e.g. CI's); each test is taken to last as long as it did there, whatever runs beside it.

    ctest-schedule.py BUILD_DIR --durations COSTDATA [--jobs 2] [--exclude-label REGEX]
        [--seed-labels system,stat] [--seed-cost 100] [--duration NAME=SECONDS]...
        [--drop-property NAME]... [--scale-label LABEL=FACTOR]...

--drop-property and --scale-label try a change before making it: the tree without RUN_SERIAL,
say, and its guests (label system) 20 % slower because they now run side by side.
"""
import argparse
import collections
import json
import re
import subprocess
import sys


def read_durations(path):
    durations = {}
    with open(path, encoding="utf-8") as cost_data:
        for line in cost_data:
            if line.startswith("---"):
                break
            name, _runs, seconds = line.rstrip("\n").rsplit(" ", 2)
            durations[name] = float(seconds)
    return durations


def read_tests(build_dir, exclude_label, dropped):
    listing = subprocess.run(["ctest", "--test-dir", build_dir, "--show-only=json-v1"],
                             capture_output=True, text=True, check=True)
    tests = {}
    for index, test in enumerate(json.loads(listing.stdout)["tests"]):
        properties = {p["name"]: p["value"] for p in test.get("properties", []) if p["name"] not in dropped}
        if exclude_label and any(re.search(exclude_label, label) for label in properties.get("LABELS", [])):
            continue
        tests[test["name"]] = {"index": index, "properties": properties}
    return tests


def dependencies(tests):
    setups = collections.defaultdict(set)
    for name, test in tests.items():
        for fixture in test["properties"].get("FIXTURES_SETUP", []):
            setups[fixture].add(name)
    needs = {}
    for name, test in tests.items():
        wanted = {d for d in test["properties"].get("DEPENDS", []) if d in tests}
        for fixture in test["properties"].get("FIXTURES_REQUIRED", []):
            wanted |= setups[fixture] - {name}
        needs[name] = wanted
    return needs


def ctest_order(tests, needs, cost):
    """cmCTestMultiProcessHandler::CreateParallelTestCostList: levels of dependencies, the
    deepest first, each sorted by cost (stable, so registration order breaks ties)."""
    levels = [set(tests)]
    while levels[-1]:
        deeper = set().union(*(needs[name] for name in levels[-1]))
        levels[0] -= deeper
        levels.append(deeper)
    order, placed = [], set()
    for level in reversed(levels):
        for name in sorted(sorted(level, key=lambda n: tests[n]["index"]), key=lambda n: -cost[n]):
            if name not in placed:
                order.append(name)
                placed.add(name)
    return order


def simulate(tests, needs, order, duration, jobs):
    now, running, done, started, locks, starts = 0.0, {}, set(), set(), set(), {}

    def serial(name):
        return bool(tests[name]["properties"].get("RUN_SERIAL"))

    def start_what_can():
        free = jobs - sum(min(jobs, int(tests[n]["properties"].get("PROCESSORS", 1))) for n in running)
        if any(serial(n) for n in running):
            return
        for name in order:
            if free <= 0:
                return
            if name in started or not needs[name] <= done:
                continue
            wanted_locks = set(tests[name]["properties"].get("RESOURCE_LOCK", []))
            if (serial(name) and running) or wanted_locks & locks:
                continue
            processors = jobs if serial(name) else min(jobs, int(tests[name]["properties"].get("PROCESSORS", 1)))
            if processors > free:
                continue
            running[name] = now + duration(name)
            starts[name] = now
            started.add(name)
            locks.update(wanted_locks)
            free -= processors
            if serial(name):
                return

    start_what_can()
    while running:
        name = min(running, key=running.get)
        now = running.pop(name)
        done.add(name)
        locks.difference_update(tests[name]["properties"].get("RESOURCE_LOCK", []))
        start_what_can()
    return now, starts


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build_dir")
    parser.add_argument("--durations", required=True, help="a CTestCostData.txt with each test's seconds")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--exclude-label", default="", help="as ctest -LE")
    parser.add_argument("--seed-labels", default="", help="as scripts/ctest-seed-costs.py --labels")
    parser.add_argument("--seed-cost", type=float, default=100.0)
    parser.add_argument("--duration", action="append", default=[], metavar="NAME=SECONDS",
                        help="a test's duration where the cost data has none or another one")
    parser.add_argument("--drop-property", action="append", default=[], metavar="NAME",
                        help="as if no test had this property (RUN_SERIAL, RESOURCE_LOCK, COST)")
    parser.add_argument("--scale-label", action="append", default=[], metavar="LABEL=FACTOR",
                        help="the tests with this label last FACTOR times as long")
    parser.add_argument("--show", type=int, default=8, help="how many of the longest tests to list")
    args = parser.parse_args()

    durations = read_durations(args.durations)
    for override in args.duration:
        name, seconds = override.rsplit("=", 1)
        durations[name] = float(seconds)
    tests = read_tests(args.build_dir, args.exclude_label, set(args.drop_property))
    for scale in args.scale_label:
        label, factor = scale.rsplit("=", 1)
        for name, test in tests.items():
            if label in test["properties"].get("LABELS", []) and name in durations:
                durations[name] *= float(factor)
    missing = sorted(n for n in tests if n not in durations)
    seed_labels = set(filter(None, args.seed_labels.split(",")))
    cost = {}
    for name, test in tests.items():
        cost[name] = float(test["properties"].get("COST", 0))
        if "COST" not in test["properties"] and seed_labels & set(test["properties"].get("LABELS", [])):
            cost[name] = args.seed_cost
    needs = dependencies(tests)
    order = ctest_order(tests, needs, cost)
    wall, starts = simulate(tests, needs, order, lambda n: durations.get(n, 0.0), args.jobs)
    busy = sum(durations.get(n, 0.0) for n in tests)
    print(f"ctest-schedule: {len(tests)} tests, {busy:.0f} s of test time; -j {args.jobs}: {wall:.0f} s wall")
    # What a background job at the lowest priority can have (scripts/test.sh's fuzz build).
    print(f"ctest-schedule: {args.jobs * wall - busy:.0f} slot-seconds idle")
    if missing:
        print(f"ctest-schedule: {len(missing)} without a duration (taken as 0 s): {' '.join(missing[:10])}"
              f"{' ...' if len(missing) > 10 else ''}")
    for name in sorted(tests, key=lambda n: -durations.get(n, 0.0))[:args.show]:
        print(f"  {name}: starts at {starts[name]:.0f} s, ends at {starts[name] + durations.get(name, 0.0):.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
