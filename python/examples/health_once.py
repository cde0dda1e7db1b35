#!/usr/bin/python3
"""Prints each sensor's state once, like `rimuctl health`.

    health_once.py [SOCKET]        (default /run/rimud/rimud.sock)
"""
import sys

import rimu


def main() -> int:
    path = sys.argv[1] if len(sys.argv) > 1 else rimu.DEFAULT_SOCKET
    try:
        with rimu.connect(path) as rimud:
            health = rimud.health()
    except rimu.RimuError as e:
        print(f"health_once: {e}", file=sys.stderr)
        return 2
    print(f"rimud {rimud.version.release}, epoch {health.epoch} at {health.time}, detector {health.detector}")
    for s in health.sensors:
        print(f"  sensor {s.id}: {s.state:8} {s.reason:22} fault {signed(s.fault_estimate)} +/- {s.fault_sigma:.4f} "
              f"m/s^2  confidence {s.confidence:.2f}")
    for w in health.warnings:
        print(f"  warning {w.code}: {w.message}")
    return 0


def signed(value: float) -> str:
    """+.4f without a "-0.0000": a value that rounds to zero is 0."""
    return f"{round(value, 4) + 0.0:+.4f}"


if __name__ == "__main__":
    sys.exit(main())
