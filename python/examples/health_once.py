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
    print(f"rimud {rimud.version.release}, epoch {health.epoch} at {health.time}, method {health.method}")
    for s in health.sensors:
        print(f"  sensor {s.id}: {s.state:8} {s.reason:22} fault {s.fault_estimate:+.4f} m/s^2  "
              f"confidence {s.confidence:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
