"""The JSON Schemas of schema/ (draft 2020-12) loaded into one validator with Debian's
python3-jsonschema, references resolved among the files themselves (never fetched)."""

from __future__ import annotations

import glob
import json
import os
from typing import Any

from jsonschema import Draft202012Validator, RefResolver

SCHEMA_DIR = os.environ.get("RIMU_SCHEMA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "schema"))


def load_all(schema_dir: str = SCHEMA_DIR) -> dict[str, dict[str, Any]]:
    """Every schema file by name (health.schema.json -> its JSON)."""
    out = {}
    for path in sorted(glob.glob(os.path.join(schema_dir, "*.schema.json"))):
        with open(path, encoding="utf-8") as f:
            out[os.path.basename(path)] = json.load(f)
    if not out:
        raise FileNotFoundError(f"no *.schema.json in {schema_dir}")
    return out


class MessageValidator:
    """Validates any object rimud emits against message.schema.json (or one class's file)."""

    def __init__(self, schema_dir: str = SCHEMA_DIR) -> None:
        self.schemas = load_all(schema_dir)
        self.store = {s["$id"]: s for s in self.schemas.values()}

    def validator(self, name: str = "message.schema.json") -> Draft202012Validator:
        schema = self.schemas[name]
        return Draft202012Validator(schema, resolver=RefResolver.from_schema(schema, store=self.store))

    def errors(self, obj: Any, name: str = "message.schema.json") -> list[str]:
        """Every violation as "path: message" (empty when the object is valid). Errors under
        if/then and $ref are flattened to their leaves, so the field at fault is named."""
        out = []

        def leaves(error: Any) -> None:
            if error.context:
                for e in error.context:
                    leaves(e)
                return
            where = "/".join(str(p) for p in error.absolute_path) or "(top)"
            out.append(f"{where}: {error.message}")

        for error in self.validator(name).iter_errors(obj):
            leaves(error)
        return sorted(set(out))
