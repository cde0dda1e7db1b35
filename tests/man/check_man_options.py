#!/usr/bin/env python3
"""Fails when an option or a subcommand of PROGRAM (as its --help lists them, subcommands'
included) is not in the manual page's source, where it is written in bold (*--json*).

    check_man_options.py PROGRAM PAGE.scd
"""

import re
import sys
from pathlib import Path

import cli_help


def main() -> int:
    program, page = sys.argv[1], Path(sys.argv[2])
    text = page.read_text(encoding="utf-8")
    # Bold in scdoc is *...*; an option may share the bold run with its alternatives
    # (*same*|*opposite*) but is always delimited by '*' or whitespace inside it.
    bold = set()
    for run in re.findall(r"\*([^*\n]+)\*", text):
        bold.update(re.split(r"[\s|,]+", run))
    missing = []
    root = cli_help.parse(program)
    for command in root.walk():
        where = " ".join([Path(program).name] + command.path)
        for option in command.options:
            if option not in bold:
                missing.append((option, f"option {option} of '{where}'"))
        for sub in command.subcommands:
            if sub.path[-1] not in bold:
                missing.append((sub.path[-1], f"command '{where} {sub.path[-1]}'"))
    if missing:
        for name, what in missing:
            print(f"{page}: {what} is in --help but not in the manual page (as *{name}*)", file=sys.stderr)
        return 1
    count = sum(len(c.options) + len(c.subcommands) for c in root.walk())
    print(f"{page.name}: all {count} options and commands of {Path(program).name} documented")
    return 0


if __name__ == "__main__":
    sys.exit(main())
