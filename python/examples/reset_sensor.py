#!/usr/bin/python3
"""Clears a sensor's latched fault (root or an admin group only), like `rimuctl reset N`.

    reset_sensor.py N [SOCKET]
"""
import sys

import rimu


def main() -> int:
    if len(sys.argv) not in (2, 3) or not sys.argv[1].isdigit():
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    path = sys.argv[2] if len(sys.argv) == 3 else rimu.DEFAULT_SOCKET
    try:
        with rimu.connect(path) as rimud:
            print(rimud.reset(int(sys.argv[1])).message)
    except rimu.ServerError as e:  # refused, no such sensor, nothing to reset
        print(f"reset_sensor: {e.message}", file=sys.stderr)
        return 1
    except rimu.RimuError as e:
        print(f"reset_sensor: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
