#!/usr/bin/python3
"""Prints this machine's apt sources for one Debian suite as one-line sources.list entries.

    apt-sources.py SUITE

The systemd guest is bootstrapped from the mirror apt is already configured with (it is the
only network there is), not from a hard-coded one. Reads /etc/apt/sources.list and the
*.list and *.sources files of /etc/apt/sources.list.d/ (the names apt itself reads), both
one-line and deb822 forms, and keeps the `deb` entries whose suite is SUITE or SUITE-* /
SUITE/* (bookworm-updates, bookworm-security). Exits 1, naming the files read, when none
matches. Standard library only.
"""

import glob
import os
import sys


def one_line_entries(path, text):
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if words[0] != "deb":
            continue
        options = ""
        if len(words) > 1 and words[1].startswith("["):
            end = next((i for i, w in enumerate(words) if w.endswith("]")), None)
            if end is None:
                raise ValueError(f"{path}:{number}: unterminated [options]")
            options = " ".join(words[1:end + 1])
            words = [words[0]] + words[end + 1:]
        if len(words) < 3:
            raise ValueError(f"{path}:{number}: a deb line needs a URI and a suite")
        yield options, words[1], words[2], words[3:]


def deb822_entries(path, text):
    # Stanzas are separated by blank lines; a continuation line starts with white space.
    for stanza in text.split("\n\n"):
        fields, key = {}, None
        for line in stanza.splitlines():
            if line.startswith("#") or not line.strip():
                continue
            if line[0] in " \t" and key:
                fields[key] += " " + line.strip()
                continue
            key, _, value = line.partition(":")
            key = key.strip().lower()
            fields[key] = value.strip()
        if not fields or fields.get("enabled", "yes").lower() == "no":
            continue
        if "deb" not in fields.get("types", "").split():
            continue
        options = f"[signed-by={fields['signed-by']}]" if fields.get("signed-by", "").startswith("/") else ""
        for uri in fields.get("uris", "").split():
            for suite in fields.get("suites", "").split():
                yield options, uri, suite, fields.get("components", "").split()


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: apt-sources.py SUITE")
    suite = sys.argv[1]
    files = ["/etc/apt/sources.list"] if os.path.exists("/etc/apt/sources.list") else []
    files += sorted(glob.glob("/etc/apt/sources.list.d/*.list") + glob.glob("/etc/apt/sources.list.d/*.sources"))
    kept = []
    for path in files:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        entries = deb822_entries(path, text) if path.endswith(".sources") else one_line_entries(path, text)
        for options, uri, entry_suite, components in entries:
            if entry_suite == suite or entry_suite.startswith(suite + "-") or entry_suite.startswith(suite + "/"):
                kept.append(" ".join(w for w in ("deb", options, uri, entry_suite, *components) if w))
    if not kept:
        sys.exit(f"apt-sources.py: no 'deb' entry for suite {suite} in {', '.join(files) or 'no apt sources files'}")
    print("\n".join(kept))


if __name__ == "__main__":
    main()
