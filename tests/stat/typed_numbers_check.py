#!/usr/bin/env python3
"""No typed measurement in a generated document's prose (issue 15 item 3): every number of
the template's text outside its {{placeholders}} must be structural (an integer 0-10: a
sensor, a pair, an F/N, a table or figure), one of the paper's printed numbers
(tests/stat/paper_numbers.csv), or a constant listed with its reason in
tests/stat/typed_numbers_allowed.csv. Anything else is a number that could go stale: make it
a {{v:NAME}} value (tools/mc/reproduction_report.cpp) or, if it truly is a constant, list it.

    typed_numbers_check.py TEMPLATE PAPER_NUMBERS.csv ALLOWED.csv
"""
import csv
import re
import sys

NUMBER = re.compile(r"(?<![\w.])[+-]?\d+(?:,\d{3})*(?:\.\d+)?(?:e-?\d+)?")


def normal(token):
    return token.lstrip("+").replace(",", "")


def data_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def prose(line):
    """The line without what is not prose: placeholders, code spans, image links."""
    line = re.sub(r"\{\{[^}]*\}\}", " ", line)
    line = re.sub(r"`[^`]*`", " ", line)
    return re.sub(r"!\[[^\]]*\]\([^)]*\)", " ", line)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__.strip().splitlines()[-1].strip())
    template, numbers, allowed = sys.argv[1:]
    paper = {normal(f"{float(r['value']):g}") for r in data_rows(numbers)}
    listed = {normal(r["number"]): r["reason"] for r in data_rows(allowed)}
    typed, used = [], set()
    for n, line in enumerate(open(template), start=1):
        for token in NUMBER.findall(prose(line)):
            value = normal(token)
            try:
                structural = float(value) == int(float(value)) and 0 <= float(value) <= 10 and "." not in value
            except ValueError:
                structural = False
            if structural or f"{float(value):g}" in paper:
                continue
            if value in listed:
                used.add(value)
                continue
            typed.append(f"{template}:{n}: typed number {token}")
    stale = sorted(set(listed) - used)
    for entry in typed:
        print(entry)
    for value in stale:
        print(f"{allowed}: {value} is listed but no longer in {template}: remove it")
    print(f"typed_numbers_check.py: {len(typed)} typed number(s), {len(stale)} stale allowance(s) in {template}")
    return 1 if typed or stale else 0


if __name__ == "__main__":
    sys.exit(main())
