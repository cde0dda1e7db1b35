"""ninja's own compile command for one object of a configured tree, made fit to time by hand:
ccache stripped (so the compiler really runs), the output a scratch object of this process's
(so the tree's object, and ninja's view of it, stay; two measurements can run side by side),
no dependency file. Shared by scripts/tu-cpu.py and scripts/unity-cpu.py."""
import os
import shlex
import subprocess
import sys


def compile_command(build, obj, tool):
    out = subprocess.run(["ninja", "-C", build, "-t", "commands", obj], check=True,
                         capture_output=True, text=True).stdout.strip().splitlines()
    if not out:
        sys.exit(f"{tool}: ninja knows no command for {obj}")
    words = shlex.split(out[-1])
    if words and os.path.basename(words[0]) == "ccache":
        words = words[1:]
    words[words.index("-o") + 1] = os.path.join(os.path.abspath(build), f"{tool}-scratch-{os.getpid()}.o")
    for flag in ("-MD", "-MMD"):
        if flag in words:
            words.remove(flag)
    for option in ("-MF", "-MT"):
        if option in words:
            i = words.index(option)
            del words[i:i + 2]
    return words
