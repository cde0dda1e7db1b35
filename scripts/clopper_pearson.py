"""One-sided Clopper-Pearson upper bound on a binomial rate (3.0 / n for no event at 95 %),
for scripts/false-isolation-bound.sh and scripts/doc_tables.py; the C++ guards use Boost.Math
(tests/stat/binomial_bound.hpp) for the same bound.

    python3 scripts/clopper_pearson.py EVENTS TRIALS [CONFIDENCE]   # prints the bound
"""
import math
import sys


def cdf(k, n, p):
    """P(X <= k) for X ~ Binomial(n, p), summed in logs (the guards' k is small)."""
    return sum(math.exp(math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1)
                        + i * math.log(p) + (n - i) * math.log1p(-p)) for i in range(k + 1))


def upper_bound(events, trials, confidence=0.95):
    """The p at which `events` or fewer in `trials` have probability 1 - confidence."""
    if trials < 1 or not 0 <= events <= trials:
        raise ValueError(f"{events} events in {trials} trials is not a count")
    if events == trials:
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(200):
        mid = (low + high) / 2
        if mid in (low, high):
            break
        low, high = (mid, high) if cdf(events, trials, mid) > 1.0 - confidence else (low, mid)
    return high


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit("usage: clopper_pearson.py EVENTS TRIALS [CONFIDENCE]")
    print(f"{upper_bound(int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]) if len(sys.argv) == 4 else 0.95):.3g}")
