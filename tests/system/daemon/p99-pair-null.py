#!/usr/bin/env python3
"""The spread of two simultaneous rimuds' epoch latency p99 by chance, and the bound it allows
(scripts/p99-pair.sh, system_power_cut's 30-slow-disk; docs/robustness.md, "The loop never
waits: two rimuds at once").

    p99-pair-null.py [--false-failure RATE] RATIOS [RATIOS ...]

Each RATIOS file (scripts/p99-pair.sh leaves one per boot) has one round a line: `KIND RATIO`,
KIND null, slow-a, slow-b, waits-a or waits-b, RATIO rimud B's p99 over rimud A's. Null rounds
(both on tmpfs) give ln(B/A)'s mean (what favours one side) and spread; the bound on slow-b's
B/A with RATE false failures (0.01, the default, or 0.001) is the one-sided prediction bound of
one more null round (Student's t, so that few rounds give a wider bound, not a falsely tight
one), and slow-a's on A/B the same from -ln(B/A). Slow rounds are printed as slow over tmpfs,
with the share of them their bound would fail; waits rounds (the negative control:
rimud-recorder-waits on the slow disk) likewise, with the share it catches.
"""
import math
import statistics
import sys

# One-sided quantiles of Student's t by degrees of freedom (scipy is not a dependency).
T_QUANTILES = {
    0.01: {1: 31.82, 2: 6.965, 3: 4.541, 4: 3.747, 5: 3.365, 6: 3.143, 7: 2.998, 8: 2.896, 9: 2.821,
           10: 2.764, 12: 2.681, 15: 2.602, 20: 2.528, 30: 2.457, 60: 2.390, 120: 2.358},
    0.001: {1: 318.3, 2: 22.33, 3: 10.21, 4: 7.173, 5: 5.893, 6: 5.208, 7: 4.785, 8: 4.501, 9: 4.297,
            10: 4.144, 12: 3.930, 15: 3.733, 20: 3.552, 30: 3.385, 60: 3.232, 120: 3.160},
}
KINDS = ("null", "slow-a", "slow-b", "waits-a", "waits-b")


def t_quantile(rate, df):
    table = T_QUANTILES[rate]
    return table[max(k for k in table if k <= df)]


def read_rounds(path):
    rounds = []
    try:
        f = open(path)
    except OSError as e:
        sys.exit(f"p99-pair-null: cannot read {path}: {e.strerror}")
    with f:
        for number, line in enumerate(f, 1):
            words = line.split()
            if len(words) != 2 or words[0] not in KINDS:
                sys.exit(f"p99-pair-null: {path}:{number}: not `{'|'.join(KINDS)} RATIO`: {line.strip()}")
            try:
                ratio = float(words[1])
            except ValueError:
                sys.exit(f"p99-pair-null: {path}:{number}: ratio is not a number: {words[1]}")
            if ratio <= 0:
                sys.exit(f"p99-pair-null: {path}:{number}: ratio must be positive: {words[1]}")
            rounds.append((words[0], ratio))
    return rounds


def slow_over_fast(kind, ratio):
    return 1 / ratio if kind.endswith("-a") else ratio


def report(name, rounds, bounds, over_is):
    if not rounds:
        return
    print(f"{name} rounds {len(rounds)}: slow/tmpfs " + ", ".join(f"{r:.2f} ({k})" for k, r in rounds) +
          f"; median {statistics.median(r for _, r in rounds):.2f}")
    if bounds is not None:
        over = sum(1 for k, r in rounds if r > bounds[k[-1]])
        print(f"{name} rounds over their bound: {over} of {len(rounds)} ({over_is})")


def main(argv):
    args = argv[1:]
    rate = 0.01
    if args[:1] == ["--false-failure"]:
        if len(args) < 2 or args[1] not in ("0.01", "0.001"):
            sys.exit("p99-pair-null: --false-failure is 0.01 or 0.001")
        rate, args = float(args[1]), args[2:]
    if not args:
        sys.exit(__doc__)
    rounds = [r for path in args for r in read_rounds(path)]
    nulls = [math.log(r) for k, r in rounds if k == "null"]
    print(f"null rounds {len(nulls)}: B/A " + ", ".join(f"{math.exp(x):.2f}" for x in nulls))
    bounds = None
    if len(nulls) >= 2:
        mean, sd = statistics.mean(nulls), statistics.stdev(nulls)
        reach = t_quantile(rate, len(nulls) - 1) * sd * math.sqrt(1 + 1 / len(nulls))
        bounds = {"b": math.exp(mean + reach), "a": math.exp(-mean + reach)}
        percent = f"{rate * 100:g}"
        print(f"ln(B/A) mean {mean:+.3f} (B/A {math.exp(mean):.2f}), sd {sd:.3f} (a factor {math.exp(sd):.2f});"
              f" slow-b's B/A bound at {percent} % false failures: {bounds['b']:.2f}")
        print(f"slow-a's A/B bound at {percent} % false failures: {bounds['a']:.2f}")
    report("slow", [(k, slow_over_fast(k, r)) for k, r in rounds if k.startswith("slow")], bounds,
           "false failures if the disk changes nothing")
    report("waits", [(k, slow_over_fast(k, r)) for k, r in rounds if k.startswith("waits")], bounds,
           "the negative control caught")


if __name__ == "__main__":
    main(sys.argv)
