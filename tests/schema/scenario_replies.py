#!/usr/bin/python3
"""Every scenario's socket replies against schema/: each scenario's log replayed by rimud with
the configuration daemon.replay.<name> wrote for it, held on a socket, asked ?HEALTH, ?STATS,
?CONFIG and ?WATCH; every reply must be valid (a bus-off, a reboot, junk traffic each reach
other fields than the sample does).

    RIMUD_BINARY=... scenario_replies.py LOG_DIR CONFIG_DIR NAME[=LOG]...

LOG defaults to LOG_DIR/NAME.log; the configuration is CONFIG_DIR/NAME.toml. The replays run
side by side. Exits 1 naming scenario, class, field and rule for each violation.
"""

import os
import sys

import rimu
from rimu_schema import MessageValidator
from rimud_process import Rimud

REQUESTS = (("?HEALTH;", "HEALTH"), ("?STATS;", "STATS"), ("?CONFIG;", "CONFIG"), ("?WATCH;", "WATCH"))


def main() -> int:
    if len(sys.argv) < 4:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    log_dir, config_dir = sys.argv[1], sys.argv[2]
    runs = []
    for arg in sys.argv[3:]:
        name, _, log = arg.partition("=")
        log = log or os.path.join(log_dir, name + ".log")
        config = os.path.join(config_dir, name + ".toml")
        runs.append((name, Rimud(["--replay", log, "--config", config, "--speed", "max", "--socket", "{socket}",
                                  "--hold"])))
    validator = MessageValidator()
    failures = 0
    try:
        for name, rimud in runs:
            rimud.wait_listening()
            rimud.wait_stderr("rimud: replayed")
            with rimu.connect(rimud.socket, timeout=10) as c:
                replies = [c.request(line, cls) for line, cls in REQUESTS]
            for reply in replies:
                for error in validator.errors(reply):
                    print(f"{name}: {reply['class']} {error}")
                    failures += 1
            print(f"{name}: {len(replies)} replies")
    finally:
        for _, rimud in runs:
            rimud.close()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
