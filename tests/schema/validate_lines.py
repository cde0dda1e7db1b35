#!/usr/bin/python3
"""Validates every line of rimud's JSON Lines outputs against schema/message.schema.json.

    validate_lines.py FILE...

Each line must be a JSON object valid under its class's schema; an empty file is an error
(an output that should hold objects but holds none proves nothing). Prints the object count
per file; exits 1 naming FILE:LINE, the field and the rule for each violation.
"""

import json
import sys

from rimu_schema import MessageValidator


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    validator = MessageValidator()
    failures = 0
    for path in sys.argv[1:]:
        objects = 0
        with open(path, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                if not line.strip():
                    continue
                objects += 1
                try:
                    obj = json.loads(line)
                except ValueError as e:
                    print(f"{path}:{number}: not JSON: {e}")
                    failures += 1
                    continue
                for error in validator.errors(obj):
                    print(f"{path}:{number}: {obj.get('class', '?') if isinstance(obj, dict) else '?'} {error}")
                    failures += 1
        if objects == 0:
            print(f"{path}: no objects")
            failures += 1
        else:
            print(f"{path}: {objects} objects")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
