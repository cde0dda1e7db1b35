#!/usr/bin/python3
"""Follows rimud's health and prints a line whenever a sensor changes state; exits 1 on the
first sensor that becomes faulty with --exit-on-fault.

    watch_faults.py [--socket PATH] [--exit-on-fault]
"""
import argparse
import sys

import rimu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--socket", default=rimu.DEFAULT_SOCKET)
    parser.add_argument("--exit-on-fault", action="store_true")
    args = parser.parse_args()
    states: dict[int, str] = {}
    try:
        with rimu.connect(args.socket) as rimud:
            for health in rimud.watch():  # pushed on every health change
                for s in health.sensors:
                    if states.get(s.id) != s.state:
                        print(f"{health.time} sensor {s.id}: {states.get(s.id, '-')} -> {s.state} ({s.reason})",
                              flush=True)
                        states[s.id] = s.state
                if args.exit_on_fault and health.in_state("faulty"):
                    return 1
    except rimu.RimuError as e:
        print(f"watch_faults: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
