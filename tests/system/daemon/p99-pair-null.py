#!/usr/bin/env python3
"""The spread of two simultaneous rimuds' epoch latency p99 by chance, and the bound it allows
(scripts/p99-pair.sh; docs/robustness.md, "The loop never waits: two rimuds at once").

    p99-pair-null.py RATIOS [RATIOS ...]

Each RATIOS file (scripts/p99-pair.sh leaves one per boot) has one round a line: `KIND RATIO`, KIND null, slow-a or slow-b, RATIO rimud B's p99
over rimud A's. Null rounds (both on tmpfs) give ln(B/A)'s mean (what favours one side) and
spread; the bound on slow-b's B/A with 1 % false failures is the one-sided 99 % prediction
bound of one more null round (Student's t, so that few rounds give a wider bound, not a
falsely tight one). Slow rounds are printed as slow over tmpfs, with the share of them that
bound would fail.
"""
import math
import statistics
import sys

# One-sided 99 % quantiles of Student's t by degrees of freedom (scipy is not a dependency).
T99 = {1: 31.82, 2: 6.965, 3: 4.541, 4: 3.747, 5: 3.365, 6: 3.143, 7: 2.998, 8: 2.896, 9: 2.821,
       10: 2.764, 12: 2.681, 15: 2.602, 20: 2.528, 30: 2.457, 60: 2.390}


def t99(df):
    return T99[max(k for k in T99 if k <= df)]


def read_rounds(path):
    rounds = []
    try:
        f = open(path)
    except OSError as e:
        sys.exit(f"p99-pair-null: cannot read {path}: {e.strerror}")
    with f:
        for number, line in enumerate(f, 1):
            words = line.split()
            if len(words) != 2 or words[0] not in ("null", "slow-a", "slow-b"):
                sys.exit(f"p99-pair-null: {path}:{number}: not `null|slow-a|slow-b RATIO`: {line.strip()}")
            try:
                ratio = float(words[1])
            except ValueError:
                sys.exit(f"p99-pair-null: {path}:{number}: ratio is not a number: {words[1]}")
            if ratio <= 0:
                sys.exit(f"p99-pair-null: {path}:{number}: ratio must be positive: {words[1]}")
            rounds.append((words[0], ratio))
    return rounds


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    rounds = [r for path in argv[1:] for r in read_rounds(path)]
    nulls = [math.log(r) for k, r in rounds if k == "null"]
    slow = [(k, r if k == "slow-b" else 1 / r) for k, r in rounds if k != "null"]
    print(f"null rounds {len(nulls)}: B/A " + ", ".join(f"{math.exp(x):.2f}" for x in nulls))
    bound = None
    if len(nulls) >= 2:
        mean, sd = statistics.mean(nulls), statistics.stdev(nulls)
        bound = math.exp(mean + t99(len(nulls) - 1) * sd * math.sqrt(1 + 1 / len(nulls)))
        print(f"ln(B/A) mean {mean:+.3f} (B/A {math.exp(mean):.2f}), sd {sd:.3f} (a factor {math.exp(sd):.2f});"
              f" slow-b's B/A bound at 1 % false failures: {bound:.2f}")
    if slow:
        print(f"slow rounds {len(slow)}: slow/tmpfs " + ", ".join(f"{r:.2f} ({k})" for k, r in slow) +
              f"; median {statistics.median(r for _, r in slow):.2f}")
        if bound is not None:
            over = sum(1 for _, r in slow if r > bound)
            print(f"slow rounds over the bound {bound:.2f}: {over} of {len(slow)}")


if __name__ == "__main__":
    main(sys.argv)
