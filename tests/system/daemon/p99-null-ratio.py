#!/usr/bin/env python3
"""How far apart two runs' epoch latency p99 fall by chance in the QEMU guest, and what
that allows 30-slow-disk to conclude (docs/performance.md, "Recorder on a slow disk").

    p99-null-ratio.py FAST:AFTER [FAST:AFTER ...]

Each argument is one boot's two tmpfs runs' p99 (same unit). Taking ln(p99) of one run as
normal with the same spread for every run, the mean |ln(a/b)| of the pairs gives that
spread; the script then prints the quantiles of slow / max(fast, after) when the disk
changes nothing (three independent runs, Monte Carlo): a bound on that ratio with a
false-failure rate of 1 - q can be no tighter than its q quantile.
"""
import math
import random
import sys


def main(argv):
    pairs = []
    for arg in argv[1:]:
        try:
            a, b = (float(x) for x in arg.split(":"))
        except ValueError:
            sys.exit(f"p99-null-ratio: not FAST:AFTER (two numbers): {arg}")
        if a <= 0 or b <= 0:
            sys.exit(f"p99-null-ratio: p99 must be positive: {arg}")
        pairs.append((a, b))
    if not pairs:
        sys.exit(__doc__)
    mean_abs = sum(abs(math.log(a / b)) for a, b in pairs) / len(pairs)
    # |X - Y| of two N(0, s^2) has mean 2 s / sqrt(pi).
    sigma = mean_abs * math.sqrt(math.pi) / 2
    print(f"pairs {len(pairs)}: tmpfs/tmpfs ratios " + ", ".join(f"{max(a, b) / min(a, b):.2f}" for a, b in pairs))
    print(f"sigma of ln(p99) per run {sigma:.2f} (a factor {math.exp(sigma):.2f})")
    rng = random.Random(1)
    n = 200_000
    ratios = sorted(math.exp(rng.gauss(0, sigma) - max(rng.gauss(0, sigma), rng.gauss(0, sigma))) for _ in range(n))
    print("slow / max(fast, after) with no effect of the disk: " +
          ", ".join(f"q{int(q * 1000) / 10:g} {ratios[int(q * n)]:.2f}" for q in (0.5, 0.9, 0.95, 0.99)))


if __name__ == "__main__":
    main(sys.argv)
