#!/usr/bin/env python3
"""Per-epoch cost of the aligner, one build against another, as a ratio of medians.

    bench/alignment/compare_runs.py BEFORE_alignment_bench AFTER_alignment_bench [ROUNDS]

Runs BM_Align of the two binaries alternately (ROUNDS times each, default 5, so that load on
a shared machine falls on both alike) and prints, per sample rate, each one's median CPU time per
recording and the ratio after / before. Both align the same recording (same seed), so the
ratio is the per-epoch cost ratio. A binary whose BM_Align takes an interpolant argument
(rate_hz/cubic) is reported per interpolant.
"""
import json
import statistics
import subprocess
import sys
from collections import defaultdict


def run(binary):
    out = subprocess.run([binary, "--benchmark_filter=BM_Align", "--benchmark_format=json",
                          "--benchmark_min_time=0.5"], check=True, capture_output=True, text=True).stdout
    times = {}
    for b in json.loads(out)["benchmarks"]:
        name = b["name"].removeprefix("BM_Align/").replace("rate_hz:", "").replace("/cubic:0", " linear")
        name = name.replace("/cubic:1", " cubic").replace("/min_time:0.500", "")
        times[name] = b["cpu_time"]
    return times


def main():
    before, after = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    samples = {before: defaultdict(list), after: defaultdict(list)}
    for _ in range(rounds):
        for binary in (before, after):
            for name, t in run(binary).items():
                samples[binary][name].append(t)
    med = {b: {n: statistics.median(v) for n, v in s.items()} for b, s in samples.items()}
    print("| case | before (ms) | after (ms) | after / before |\n|---|---|---|---|")
    for name, t_after in sorted(med[after].items()):
        rate, _, kind = name.partition(" ")
        # The same case, or the rate alone for a before-binary without the interpolant argument.
        t_before = med[before].get(name, med[before].get(rate))
        if t_before is None:
            continue
        label = f"{rate} Hz, {kind}" if kind else f"{rate} Hz"
        print(f"| {label} | {t_before:.2f} | {t_after:.2f} | {t_after / t_before:.2f} |")


if __name__ == "__main__":
    main()
