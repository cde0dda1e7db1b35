"""What a CLI11 program's --help says it accepts: its options and its subcommands, each
subcommand's own options read from `PROGRAM SUBCOMMAND --help`."""

import re
import subprocess
from dataclasses import dataclass, field

# "  -o,--output TEXT   ..." / "  --hold Needs: ..." : the names before the first space.
OPTION_LINE = re.compile(r"^  (-[^\s]+)")
# "  health   per-sensor health now" in the Subcommands: section.
SUBCOMMAND_LINE = re.compile(r"^  ([A-Za-z0-9][A-Za-z0-9_-]*)(\s|$)")


@dataclass
class Command:
    path: list[str]
    options: list[str] = field(default_factory=list)  # "-h", "--help", "--json", ...
    subcommands: list["Command"] = field(default_factory=list)

    def walk(self):
        yield self
        for sub in self.subcommands:
            yield from sub.walk()


def help_text(argv: list[str]) -> str:
    run = subprocess.run(argv + ["--help"], capture_output=True, text=True, timeout=60)
    if run.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} --help exited {run.returncode}: {run.stderr.strip()}")
    return run.stdout


def parse(program: str, path: list[str] | None = None) -> Command:
    path = path or []
    command = Command(path)
    section = ""
    for line in help_text([program] + path).splitlines():
        if re.match(r"^[A-Z][A-Za-z ]*:$", line):
            section = line[:-1]
            continue
        if section == "Options" and (m := OPTION_LINE.match(line)):
            command.options += m.group(1).split(",")
        elif section == "Subcommands" and (m := SUBCOMMAND_LINE.match(line)):
            command.subcommands.append(parse(program, path + [m.group(1)]))
    if not command.options:
        raise RuntimeError(f"{program} {' '.join(path)} --help: no Options: section found (not CLI11's layout?)")
    return command
