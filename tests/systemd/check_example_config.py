#!/usr/bin/python3
"""Checks systemd/rimud.toml, the example /etc/rimud/rimud.toml, against rimud itself.

    check_example_config.py RIMUD EXAMPLE

- rimud --check-config accepts the example as it is, and its effective configuration is the
  built-in default one (the example's [[source]] is the default installation's).
- Uncommenting every `# key = value` line (one space after the #: the commented defaults)
  still gives exactly the default configuration: every shown value is the default.
- Every key of the default effective configuration's tables is in the example, active or
  commented ([[node]] and [[source]] entries aside: those are per installation).
Standard library only (tomllib, Python 3.11).
"""

import re
import subprocess
import sys
import tempfile
import tomllib

COMMENTED_DEFAULT = re.compile(r"^# ([a-z0-9_]+ = .*?)(\s{2,}\(.*\))?$")


def effective(rimud, path):
    run = subprocess.run([rimud, "--check-config", path], capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"rimud --check-config {path} exited {run.returncode}:\n{run.stderr}{run.stdout}")
    return tomllib.loads(run.stdout)


def flat(table, prefix=""):
    """{"fdi.sequential.pair_penalty": 10.0, ...} without the per-installation arrays of tables."""
    out = {}
    for key, value in table.items():
        if key in ("node", "source") and not prefix:
            continue
        if isinstance(value, dict):
            out.update(flat(value, prefix + key + "."))
        else:
            out[prefix + key] = value
    return out


def differences(got, want):
    g, w = flat(got), flat(want)
    diff = [f"{k} = {g.get(k, '<absent>')} (default {w.get(k, '<absent>')})" for k in sorted(set(g) | set(w)) if g.get(k) != w.get(k)]
    for key in ("node", "source"):
        if got.get(key) != want.get(key):
            diff.append(f"[[{key}]] differs")
    return diff


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: check_example_config.py RIMUD EXAMPLE")
    rimud, example = sys.argv[1], sys.argv[2]
    failures = []
    with tempfile.TemporaryDirectory() as work:
        empty = f"{work}/empty.toml"
        open(empty, "w").close()
        defaults = effective(rimud, empty)

        as_shipped = effective(rimud, example)
        for d in differences(as_shipped, defaults):
            failures.append(f"as shipped, not the default: {d}")

        with open(example, encoding="utf-8") as f:
            lines = f.read().splitlines()
        uncommented, shown = [], 0
        for line in lines:
            m = COMMENTED_DEFAULT.match(line)
            if m:
                shown += 1
                uncommented.append(m.group(1))
            else:
                uncommented.append(line)
        everything = f"{work}/uncommented.toml"
        with open(everything, "w", encoding="utf-8") as f:
            f.write("\n".join(uncommented) + "\n")
        all_shown = effective(rimud, everything)
        for d in differences(all_shown, defaults):
            failures.append(f"a commented value is not the default: {d}")

        present = set(flat(tomllib.loads("\n".join(uncommented))))
        missing = sorted(set(flat(defaults)) - present)
        if missing:
            failures.append("keys of the default configuration missing from the example: " + ", ".join(missing))

    for f in failures:
        print(f"FAIL {example}: {f}")
    if failures:
        sys.exit(1)
    print(f"{example}: loads to the defaults; {shown} commented defaults, all equal to rimud's; "
          f"all {len(flat(defaults))} keys present")


if __name__ == "__main__":
    main()
