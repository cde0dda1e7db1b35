#!/usr/bin/env python3
"""The bash completion of PROGRAM (completion/NAME), sourced in a real bash with
bash-completion loaded: `complete -p NAME` names a function, and completing "--" after each
command offers every long option that command's --help lists (and nothing that is no option
of it or of the commands above it), an empty word at a level with commands offers them all,
and a prefix completes to its option.

    check_completion.py PROGRAM COMPLETION_FILE
"""

import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "man"))
import cli_help  # noqa: E402

BASH_COMPLETION = "/usr/share/bash-completion/bash_completion"


def bash(script: str) -> str:
    run = subprocess.run(["bash", "--norc", "--noprofile", "-c", script], capture_output=True, text=True, timeout=60)
    if run.returncode != 0:
        raise RuntimeError(f"bash failed ({run.returncode}): {run.stderr.strip()}\nscript:\n{script}")
    return run.stdout


def shell_word(word: str) -> str:
    return "'" + word.replace("'", "'\\''") + "'"


def complete_all(name: str, file: str, queries: list[list[str]]) -> list[set[str]]:
    """What the completion offers for the last word of each query, as bash would ask it
    (COMP_WORDS, COMP_CWORD, COMP_LINE, COMP_POINT; the function called with the command,
    the word and the word before it), all in one bash."""
    script = [f"source {BASH_COMPLETION}", f"source {shell_word(file)}", f"spec=$(complete -p {name})",
              'fn=${spec#*-F }; fn=${fn%% *}']
    for words in queries:
        line = " ".join([name] + words)
        script += [
            f"COMP_WORDS=({' '.join(shell_word(w) for w in [name] + words)}); COMP_CWORD={len(words)}",
            f"COMP_LINE={shell_word(line)}; COMP_POINT=${{#COMP_LINE}}; COMPREPLY=()",
            # A completion that offers nothing returns non-zero: that is an answer, not an error.
            f'"$fn" {name} {shell_word(words[-1])} {shell_word(([name] + words)[-2])} || true',
            "echo '@@query'; printf '%s\\n' \"${COMPREPLY[@]}\"",
        ]
    answers = bash("\n".join(script)).split("@@query\n")[1:]
    if len(answers) != len(queries):
        raise RuntimeError(f"bash answered {len(answers)} of {len(queries)} completion queries")
    return [{w for w in a.splitlines() if w} for a in answers]


def main() -> int:
    program, file = sys.argv[1], str(Path(sys.argv[2]).resolve())
    name = Path(program).name
    problems = []
    spec = bash(f"source {BASH_COMPLETION}; source {shell_word(file)}; complete -p {name}").strip()
    if " -F " not in spec or not spec.endswith(f" {name}"):
        problems.append(f"complete -p {name} says '{spec}', not a function for {name}")
    root = cli_help.parse(program)
    # (query words, check(offered) -> problems)
    checks = []
    for command in root.walk():
        where = " ".join([name] + command.path)
        wanted = {o for o in command.options if o.startswith("--")}
        # Options of the commands above are accepted too (rimuctl's global options may follow
        # the command).
        allowed = set(wanted)
        node = root
        for part in command.path:
            allowed |= {o for o in node.options if o.startswith("--")}
            node = next(s for s in node.subcommands if s.path[-1] == part)

        def all_options(offered, where=where, wanted=wanted, allowed=allowed):
            offered = {w for w in offered if w.startswith("--")}
            return ([f"'{where} --<TAB>' does not offer {o}" for o in sorted(wanted - offered)] +
                    [f"'{where} --<TAB>' offers {o}, which --help does not list" for o in sorted(offered - allowed)])
        checks.append((command.path + ["--"], all_options))
        if command.subcommands:
            subs = {s.path[-1] for s in command.subcommands}

            def all_commands(offered, where=where, subs=subs):
                return [f"'{where} <TAB>' does not offer the command {s}" for s in sorted(subs - offered)]
            checks.append((command.path + [""], all_commands))
        # The shortest prefix of each option that no other option shares completes to it alone;
        # an option that is a prefix of another (--slcan, --slcan-timestamps) gives both.
        for option in sorted(wanted):
            prefix = next((option[:n] for n in range(3, len(option) + 1)
                           if not any(o != option and o.startswith(option[:n]) for o in allowed)), option)
            expected = {o for o in allowed if o.startswith(prefix)}

            def one_option(offered, where=where, prefix=prefix, expected=expected):
                return [] if offered == expected else [
                    f"'{where} {prefix}<TAB>' gives {sorted(offered)}, not {sorted(expected)}"]
            checks.append((command.path + [prefix], one_option))
    answers = complete_all(name, file, [words for words, _ in checks])
    for (_, check), offered in zip(checks, answers):
        problems += check(offered)
    for p in problems:
        print(f"{file}: {p}", file=sys.stderr)
    if problems:
        return 1
    print(f"{name}: {spec}; {len(checks)} completions asked, every command and option of --help offered")
    return 0


if __name__ == "__main__":
    sys.exit(main())
