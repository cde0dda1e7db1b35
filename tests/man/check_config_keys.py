#!/usr/bin/env python3
"""Fails when a configuration key rimud accepts is not in rimud.toml(5), or the page
documents one rimud does not accept.

    check_config_keys.py RIMUD rimud.toml.5.scd

The keys come from rimud itself: an unknown key in a table makes `rimud --check-config`
name every key known there ("imu.zz: unknown key (known here: node_count, ...)"), so each
table is probed with one, the root first for the table names, then each table's keys for
sub-tables ([fdi.sequential]). The page has a section per table (# [imu], # [[source]],
# [fdi.sequential]) with an entry per key (*node_count* = ...).
"""

import re
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = "zz_rimud_probe"


def known_keys(rimud: str, header: str, dotted: str) -> list[str] | None:
    """The keys rimud knows in the table under HEADER ("" for the root), or None when it is
    not a table of that form."""
    with tempfile.NamedTemporaryFile("w", suffix=".toml") as f:
        f.write(f"{header}\n{PROBE} = 1\n")
        f.flush()
        run = subprocess.run([rimud, "--check-config", f.name], capture_output=True, text=True, timeout=60)
    pattern = re.escape(dotted + PROBE) + r": unknown key \(known here: ([^)]*)\)"
    m = re.search(pattern, run.stderr)
    return [k.strip() for k in m.group(1).split(",")] if m else None


def tables(rimud: str) -> dict[str, list[str]]:
    """{"[imu]": [...], "[[source]]": [...], "[fdi.sequential]": [...]}: every table and its
    keys, sub-tables' names excluded from their parent's keys."""
    root = known_keys(rimud, "", "")
    if root is None:
        raise RuntimeError(f"{rimud} --check-config did not name the known keys of the root table")
    found: dict[str, list[str]] = {}
    for name in root:
        if (keys := known_keys(rimud, f"[{name}]", f"{name}.")) is not None:
            header = f"[{name}]"
        elif (keys := known_keys(rimud, f"[[{name}]]", f"{name}[0].")) is not None:
            header = f"[[{name}]]"
        else:
            raise RuntimeError(f"{rimud}: '{name}' is neither a table nor an array of tables")
        scalars = []
        for key in keys:
            sub = known_keys(rimud, f"[{name}.{key}]", f"{name}.{key}.") if header == f"[{name}]" else None
            if sub is None:
                scalars.append(key)
            else:
                found[f"[{name}.{key}]"] = sub
        found[header] = scalars
    return found


def documented(page: Path) -> dict[str, list[str]]:
    sections: dict[str, list[str]] = {}
    current = None
    for line in page.read_text(encoding="utf-8").splitlines():
        if m := re.match(r"^# (\[\[?[a-z_.]+\]\]?)$", line):
            current = sections.setdefault(m.group(1), [])
        elif line.startswith("# "):
            current = None
        elif current is not None and (m := re.match(r"^\*([a-z0-9_]+)\* = ", line)):
            current.append(m.group(1))
    return sections


def main() -> int:
    rimud, page = sys.argv[1], Path(sys.argv[2])
    accepted = tables(rimud)
    written = documented(page)
    problems = []
    for header, keys in accepted.items():
        if header not in written:
            problems.append(f"table {header} (keys {', '.join(keys)}) has no section '# {header}'")
            continue
        problems += [f"{header} {k}: accepted by rimud, not documented" for k in keys if k not in written[header]]
    for header, keys in written.items():
        if header not in accepted:
            problems.append(f"section '# {header}' documents a table rimud does not accept")
            continue
        problems += [f"{header} {k}: documented, but rimud does not accept it" for k in keys if k not in accepted[header]]
    for p in problems:
        print(f"{page}: {p}", file=sys.stderr)
    if problems:
        return 1
    print(f"{page.name}: all {sum(map(len, accepted.values()))} keys of {len(accepted)} tables documented")
    return 0


if __name__ == "__main__":
    sys.exit(main())
