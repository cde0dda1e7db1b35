#!/usr/bin/python3
"""Word-for-word messages of a program that reads a file: every case of a messages file is
written to a file of its own, the program is run on it, and its exit status, standard error
and standard output must be exactly the ones recorded.

    check_messages.py MESSAGES PROGRAM [ARG...]

Each ARG "{}" is replaced by the case's file name (the program runs in the directory that
holds the cases, so its messages name "NAME.toml"). MESSAGES holds cases in this form:

    === NAME
    (the file, as many lines as it has)
    --- exit STATUS
    (standard error, as many lines as it has)

Standard output must be empty. With --record, MESSAGES is rewritten from what the program
says instead (to add cases; the diff is then the review).
"""
import os
import re
import subprocess
import sys
import tempfile


def parse(data):
    cases = []
    for block in re.split(rb"(?m)^=== ", data)[1:]:
        header, _, rest = block.partition(b"\n")
        m = re.search(rb"(?m)^--- exit (-?\d+)\n", rest)
        if m is None:
            sys.exit(f"case {header.decode()}: no '--- exit STATUS' line")
        cases.append((header.decode().strip(), rest[:m.start()], int(m.group(1)), rest[m.end():]))
    return cases


def run(directory, name, text, command):
    path = os.path.join(directory, name + ".toml")
    with open(path, "wb") as f:
        f.write(text)
    argv = [a.replace("{}", name + ".toml") for a in command]
    return subprocess.run(argv, cwd=directory, capture_output=True, timeout=60)


def main():
    args = sys.argv[1:]
    record = args[:1] == ["--record"]
    if record:
        args = args[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    messages, command = args[0], args[1:]
    if os.sep in command[0]:
        command[0] = os.path.abspath(command[0])  # the cases run in a directory of their own
    with open(messages, "rb") as f:
        cases = parse(f.read())
    failures = 0
    recorded = []
    with tempfile.TemporaryDirectory() as directory:
        for name, text, status, stderr in cases:
            p = run(directory, name, text, command)
            recorded.append(b"=== %s\n%s--- exit %d\n%s" % (name.encode(), text, p.returncode, p.stderr))
            if not record and (p.returncode, p.stderr, p.stdout) != (status, stderr, b""):
                failures += 1
                print(f"--- {name}: expected exit {status}, got {p.returncode}")
                sys.stdout.write("expected:\n" + stderr.decode(errors="replace"))
                sys.stdout.write("got:\n" + p.stderr.decode(errors="replace") + p.stdout.decode(errors="replace"))
    if record:
        with open(messages, "wb") as f:
            f.write(b"".join(recorded))
        print(f"{len(cases)} cases recorded in {messages}")
        return 0
    print(f"{len(cases) - failures} of {len(cases)} cases say exactly what {messages} records")
    return 1 if failures or not cases else 0


if __name__ == "__main__":
    sys.exit(main())
