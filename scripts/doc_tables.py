#!/usr/bin/env python3
"""The generated parts of docs/fdi.md section 4, from the committed CSVs under docs/figures/
and tests/stat/online_targets.csv, so a typed number there cannot go stale.

A generated part sits between `<!-- generated: NAME -->` and `<!-- end generated -->`
(on one line, or on lines of their own); the prose around it is left alone.

    python3 scripts/doc_tables.py [--check] [--figures DIR] [DOC]

Rewrites DOC (default docs/fdi.md) in place, or with --check exits 1 and prints a diff if
any part differs from what the CSVs give (the CTest stat.docs.fdi). Every part it knows is
listed in PARTS; an unknown NAME, or a part missing from the document, is an error.
"""
import argparse
import csv
import difflib
import math
import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import clopper_pearson  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
MARK = re.compile(r"<!-- generated: ([a-z_]+) -->(.*?)<!-- end generated -->", re.S)

# Issue 15's goals: (pair, F/N, horizon) -> (exactly isolated at least, wrong at most or None).
GOALS = {
    ("1-2", "3", "50"): (0.95, 0.005),
    ("1-2", "5", "50"): (0.995, None),
    ("1-4", "3", "50"): (0.995, None),
    ("1", "2", "50"): (0.995, None),
}
HEALTHY_GOAL_PER_EPOCH = 1e-7


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def percent(count, of):
    share = 100.0 * count / of
    if count == 0:
        return "0 %"
    # Two decimals where the goals are half a point apart, else one (rounded half up, on the
    # exact count, as a reader would round it).
    if share >= 99.0:
        decimals = 2
    elif share < 1.0:
        return f"{share:.2g} %"
    else:
        decimals = 1
    scale = 10 ** decimals
    return f"{(count * 100 * scale * 2 + of) // (2 * of) / scale:.{decimals}f} %"


def case_name(pair, fn, horizon):
    who = f"pair {pair}" if "-" in pair else "single fault"
    return f"{who}, F/N {fn}" + (f", within {horizon} epochs" if horizon != "50" else "")


def goal_text(goal):
    if goal is None:
        return "no rate goal"
    at_least, wrong = goal
    return f">= {100 * at_least:g} %" + (f", wrong <= {100 * wrong:g} %" if wrong is not None else "")


def met(row, goal):
    if goal is None:
        return "-"
    n = int(row["trials"])
    ok = int(row["isolated_pair_within_horizon"]) >= goal[0] * n
    if goal[1] is not None:
        ok = ok and int(row["false_isolations"]) <= goal[1] * n
    return "yes" if ok else "**no**"


def online_targets_table(figures):
    by_case = {}
    for r in rows(figures / "online_targets.csv"):
        by_case.setdefault((r["pair"], r["fn"], r["horizon"]), {})[r["method"]] = r
    healthy = {r["method"]: r for r in rows(figures / "online_healthy.csv")}
    epochs = int(healthy["sequential"]["epochs"])
    lines = ["| case (issue 15 goal) | sequential | epsa, 3 of 5 | modified-epsa, 3 of 5 | goal met? |",
             "|---|---|---|---|---|"]
    seq_events = int(healthy["sequential"]["false_isolations"])
    bound = clopper_pearson.upper_bound(seq_events, epochs)
    # The claim itself rests on the longer run of independent seeds (false_isolation_bound).
    long_run = rows(figures / "false_isolation_rest.csv")
    long_events = sum(int(r["false_isolations"]) for r in long_run)
    long_epochs = sum(int(r["epochs"]) for r in long_run)
    long_bound = clopper_pearson.upper_bound(long_events, long_epochs)
    shown = "yes" if long_bound <= HEALTHY_GOAL_PER_EPOCH else "**no**"
    lines.append(f"| false isolations, fault-free, {epochs:,} epochs (<= {HEALTHY_GOAL_PER_EPOCH:g} per epoch) "
                 f"| **{seq_events}** (95 % bound {bound:.2g}) | {healthy['epsa']['false_isolations']} "
                 f"| {healthy['modified-epsa']['false_isolations']} "
                 f"| {shown}: {long_events} in {long_epochs:,} epochs of independent seeds, bound {long_bound:.3g} |")
    for case, by_method in by_case.items():
        goal = GOALS.get(case)
        cells = []
        for method in ("sequential", "epsa", "modified-epsa"):
            r = by_method[method]
            n = int(r["trials"])
            text = percent(int(r["isolated_pair_within_horizon"]), n)
            text = f"**{text}**" if method == "sequential" else text
            extra = f"wrong {percent(int(r['false_isolations']), n)}"
            if case[2] != "50":
                extra = f"median {r['latency_median']}, p95 {r['latency_p95']}"
            cells.append(f"{text} ({extra})")
        lines.append(f"| {case_name(*case)} ({goal_text(goal)}) | " + " | ".join(cells) +
                     f" | {met(by_method['sequential'], goal)} |")
    return "\n".join(lines)


def latency_line(figures):
    parts = []
    for r in rows(figures / "online_targets.csv"):
        if r["method"] == "sequential" and r["horizon"] == "50":
            parts.append(f"{case_name(r['pair'], r['fn'], r['horizon'])}: {r['latency_median']} / {r['latency_p95']}")
    return "; ".join(parts)


CONDITIONS = ["rest", "manoeuvre 2", "manoeuvre 2, bias walk 2e-4", "manoeuvre 2, timing error 2 ms reported",
              "manoeuvre 2, timing error 2 ms unreported"]
HEADINGS = ["rest", "manoeuvre 2", "+ bias walk 2e-4", "+ timing error, reported", "+ timing error, unreported"]


def detector_rows_table(figures):
    table = {}
    for r in rows(figures / "detector_rows.csv"):
        table.setdefault((r["pair"], r["fn"], r["horizon"]), {})[r["condition"]] = r
    lines = ["| case (issue 15 goal) | " + " | ".join(HEADINGS) + " |", "|---" * (len(HEADINGS) + 1) + "|"]
    for case, by_condition in table.items():
        cells = []
        for condition in CONDITIONS:
            r = by_condition[condition]
            n = int(r["trials"])
            wrong = int(r["false_isolations"])
            # A wrong-isolation share above 2 % is what a reader must not miss.
            wrong_text = percent(wrong, n) if wrong <= 0.02 * n else f"**{percent(wrong, n)}**"
            extra = f"median {r['latency_median']}" if case[2] != "50" else wrong_text
            cells.append(f"{percent(int(r['isolated_pair_within_horizon']), n)} ({extra})")
        lines.append(f"| {case_name(*case)} ({goal_text(GOALS.get(case))}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def failing_tail(n, q0, q1, alpha):
    """A guard's miss (or event) count at which it fails, P(that or more | q0) < alpha: the
    count, its exact size at q0 and its power at q1 (log space: the pmf underflows otherwise)."""
    def log_pmf(i, q):
        return (math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1)
                + i * math.log(q) + (n - i) * math.log1p(-q))

    def tail(c, q):  # P(X >= c), summed until the terms no longer matter
        terms, i = [], c
        while i <= n:
            terms.append(log_pmf(i, q))
            if len(terms) > 1 and terms[-1] < terms[0] - 50 and terms[-1] < terms[-2]:
                break
            i += 1
        top = max(terms)
        return math.exp(top) * sum(math.exp(t - top) for t in terms)

    c = int(n * q0)
    while tail(c, q0) >= alpha:
        c += 1
    while c > 0 and tail(c - 1, q0) < alpha:
        c -= 1
    return c, tail(c, q0), tail(c, q1)


def options(tokens):
    """`--name value` pairs and bare `--flag`s."""
    out, i = {}, 0
    while i < len(tokens):
        has_value = i + 1 < len(tokens) and not tokens[i + 1].startswith("--")
        out[tokens[i]] = tokens[i + 1] if has_value else ""
        i += 2 if has_value else 1
    return out


def guard_list(_figures):
    """tests/stat/online_targets.csv as the guards judge it (online_targets_check's rule and
    defaults: alpha 1e-3; power at twice the allowed miss or wrong rate, at ten times the
    healthy rate)."""
    alpha = 1e-3
    lines = [f"| CTest `stat.online.*` | label | row | fails at | false-fail probability at the goal "
             f"| power |", "|---|---|---|---|---|---|"]
    with open(ROOT / "tests/stat/online_targets.csv") as f:
        for line in f:
            if not line[:1].isalpha():
                continue
            name, label, arguments = line.rstrip("\n").split(",", 2)
            a = options(arguments.split())
            if "--healthy" in a:
                n, rate = int(float(a["--epochs"])), float(a["--rate-at-most"])
                c, size, power = failing_tail(n, rate, 10 * rate, alpha)
                row = f"healthy, {n:,} epochs, <= {rate:g} per epoch"
                fails = f">= {c} false isolations"
                power_text = f"{power:.2g} at {10 * rate:g}"
            else:
                n, goal = int(a["--trials"]), float(a["--goal"])
                c, size, power = failing_tail(n, 1 - goal, 2 * (1 - goal), alpha)
                row = f"{case_name(a['--pair'], a['--fn'], a['--horizon'])}, {n:,} trials, >= {100 * goal:g} %"
                fails = f"<= {n - c} of {n:,}"
                power_text = f"{power:.2g} at {100 * (1 - 2 * (1 - goal)):g} %"
                if "--wrong-at-most" in a:
                    wrong = float(a["--wrong-at-most"])
                    cw, size_w, power_w = failing_tail(n, wrong, 2 * wrong, alpha)
                    row += f", wrong <= {100 * wrong:g} %"
                    fails += f"; wrong >= {cw}"
                    size = max(size, size_w)
                    power_text += f"; wrong: {power_w:.2g} at {200 * wrong:g} %"
            conditions = [c for c in ("--manoeuvre", "--bias-walk", "--timing-error") if c in a]
            if conditions:
                row += " (" + ", ".join(f"{c[2:]} {a[c]}" for c in conditions) + ")"
            lines.append(f"| `{name}` | `{label}` | {row} | {fails} | {size:.2g} | {power_text} |")
    return "\n".join(lines)


def false_isolation_bound(figures):
    parts = []
    for file, condition in (("false_isolation_rest.csv", "at rest"),
                            ("false_isolation_manoeuvre_timing.csv",
                             "under manoeuvre 2 and a 2 ms timing error, reported and weighed"),
                            ("false_isolation_manoeuvre_timing_unreported.csv", "the same error unreported"),
                            ("false_isolation_manoeuvre_bias_walk.csv",
                             "under manoeuvre 2 with the bias walk on (false: a sensor isolated within its bias budget)")):
        seeds = rows(figures / file)
        events = sum(int(r["false_isolations"]) for r in seeds)
        epochs = sum(int(r["epochs"]) for r in seeds)
        bound = clopper_pearson.upper_bound(events, epochs)
        parts.append(f"{condition}, **{events} false isolations in {epochs:,} epochs** ({len(seeds)} seeds x 8 "
                     f"streams), 95 % upper bound {bound:.3g} per epoch")
    return "; ".join(parts)


PARTS = {
    "online_targets_table": online_targets_table,
    "latency_line": latency_line,
    "detector_rows_table": detector_rows_table,
    "stat_guards": guard_list,
    "false_isolation_bound": false_isolation_bound,
}


def render(text, figures):
    seen = set()

    def replace(match):
        name, old = match.group(1), match.group(2)
        if name not in PARTS:
            raise SystemExit(f"doc_tables.py: unknown generated part '{name}' (known: {', '.join(PARTS)})")
        seen.add(name)
        body = PARTS[name](figures)
        # A part on lines of its own keeps them; an inline one stays inline.
        return f"<!-- generated: {name} -->" + (f"\n{body}\n" if old.startswith("\n") else body) + \
            "<!-- end generated -->"

    out = MARK.sub(replace, text)
    return out, set(PARTS) - seen


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 on a difference")
    parser.add_argument("--figures", type=pathlib.Path, default=ROOT / "docs/figures")
    parser.add_argument("doc", nargs="?", type=pathlib.Path, default=ROOT / "docs/fdi.md")
    args = parser.parse_args()
    text = args.doc.read_text()
    out, missing = render(text, args.figures)
    if missing:
        raise SystemExit(f"doc_tables.py: {args.doc} has no generated part {', '.join(sorted(missing))}")
    if args.check:
        if out != text:
            sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), out.splitlines(True),
                                                       str(args.doc), "generated now"))
            print(f"doc_tables.py: {args.doc} is stale; regenerate it: python3 scripts/doc_tables.py", file=sys.stderr)
            return 1
        print(f"doc_tables.py: {args.doc}'s generated parts match {args.figures}")
        return 0
    args.doc.write_text(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
