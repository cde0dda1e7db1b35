#!/usr/bin/env python3
"""Gives CTest a first guess at the cost of the minutes-long tests of a build tree that has
never run its tests (a clean clone, CI): ctest starts the costliest tests first, but with no
Testing/Temporary/CTestCostData.txt every test costs 0 and runs in registration order, which
left the QEMU guests, registered last, starting last and overlapping little
(docs/performance.md, "CI time"). Every test carrying one of the labels and no COST property
of its own is written into the cost file at the given cost, counted as 0 previous runs, so
ctest replaces the guess with the measured time after one run. A tree with cost data keeps it.

    ctest-seed-costs.py BUILD_DIR --labels system,stat [--cost 100]
"""
import argparse
import json
import os
import subprocess
import sys


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build_dir")
    parser.add_argument("--labels", required=True, help="comma-separated labels of minutes-long tests")
    parser.add_argument("--cost", type=float, default=100.0, help="the cost (seconds) to guess")
    args = parser.parse_args()
    cost_file = os.path.join(args.build_dir, "Testing", "Temporary", "CTestCostData.txt")
    if os.path.exists(cost_file):
        print(f"ctest-seed-costs: {cost_file} exists: the measured costs stand")
        return 0
    listing = subprocess.run(["ctest", "--test-dir", args.build_dir, "--show-only=json-v1"],
                             capture_output=True, text=True)
    if listing.returncode != 0:
        print(f"ctest-seed-costs: ctest --show-only failed in {args.build_dir}:\n{listing.stderr}", file=sys.stderr)
        return 1
    long_labels = set(args.labels.split(","))
    seeded = []
    for test in json.loads(listing.stdout)["tests"]:
        properties = {p["name"]: p["value"] for p in test.get("properties", [])}
        if "COST" not in properties and long_labels & set(properties.get("LABELS", [])):
            seeded.append(test["name"])
    os.makedirs(os.path.dirname(cost_file), exist_ok=True)
    with open(cost_file, "w", encoding="utf-8") as out:
        out.writelines(f"{name} 0 {args.cost:g}\n" for name in seeded)
        out.write("---\n")
    print(f"ctest-seed-costs: {len(seeded)} test(s) labelled {args.labels} without a COST start first"
          f" (cost {args.cost:g}): {' '.join(seeded)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
