"""Strict decoding of protocol objects (parsed JSON) into rimu.messages' dataclasses.

Every declared field is checked: a missing required field or a value of the wrong type is a
ProtocolError naming the field's path (``HEALTH.sensors[2].confidence``), never a KeyError or a
TypeError later in the caller's code. Fields a dataclass does not declare are ignored, as the
protocol asks of clients (a newer rimud's minor version only adds).
"""

from __future__ import annotations

import dataclasses
import datetime
import types
import typing
from typing import Any, TypeVar, Union

from .errors import ProtocolError

T = TypeVar("T")

_TYPE_NAMES = {int: "an integer", float: "a number", str: "a string", bool: "true or false"}


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _decode_value(kind: Any, value: Any, where: str) -> Any:
    origin = typing.get_origin(kind)
    if kind is Any:
        return value
    if origin in (Union, types.UnionType):
        options = typing.get_args(kind)
        if value is None:
            if type(None) in options:
                return None
            raise ProtocolError(f"{where} is null, expected a value")
        (inner,) = [o for o in options if o is not type(None)]
        return _decode_value(inner, value, where)
    if origin is list:
        (item,) = typing.get_args(kind)
        if not isinstance(value, list):
            raise ProtocolError(f"{where} is {_describe(value)}, expected an array")
        return [_decode_value(item, v, f"{where}[{i}]") for i, v in enumerate(value)]
    if origin is dict:
        if not isinstance(value, dict):
            raise ProtocolError(f"{where} is {_describe(value)}, expected an object")
        return dict(value)
    if dataclasses.is_dataclass(kind):
        if not isinstance(value, dict):
            raise ProtocolError(f"{where} is {_describe(value)}, expected an object")
        return _decode_fields(kind, value, where)
    # JSON has no bool/int overlap, Python does (True is an int): refuse it explicitly.
    if kind is bool:
        ok = isinstance(value, bool)
    elif kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            value = float(value)
    elif kind is str:
        ok = isinstance(value, str)
    else:  # pragma: no cover - a type this module's dataclasses do not use
        raise TypeError(f"no decoder for {kind!r}")
    if not ok:
        raise ProtocolError(f"{where} is {_describe(value)}, expected {_TYPE_NAMES[kind]}")
    return value


def _decode_fields(cls: type[T], obj: dict[str, Any], where: str) -> T:
    hints = typing.get_type_hints(cls)
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.name == "raw":
            values["raw"] = obj
            continue
        if f.name not in obj:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ProtocolError(f"{where} has no '{f.name}'")
            continue
        values[f.name] = _decode_value(hints[f.name], obj[f.name], f"{where}.{f.name}")
    return cls(**values)


def decode(cls: type[T], obj: dict[str, Any]) -> T:
    """One protocol object (already parsed JSON) as the dataclass `cls`; ProtocolError if it
    does not fit."""
    return _decode_fields(cls, obj, str(obj.get("class", cls.__name__)))


def parse_time(text: str | None) -> datetime.datetime | None:
    """An ISO-8601 UTC time of the protocol (``2025-12-06T05:46:40.123456Z``) as an aware
    datetime; None stays None."""
    if text is None:
        return None
    try:
        return datetime.datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError as e:
        raise ProtocolError(f"time {text!r} is not ISO-8601: {e}") from None
