"""Helpers for the frozen, keyword-only config dataclasses: to and from plain dicts, with checks."""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from typing import Any, TypeVar

from afford.errors import InputError

T = TypeVar("T")


def to_dict(config: Any) -> dict[str, Any]:
    """A config dataclass as a JSON-serialisable dict (tuples become lists)."""

    def plain(value: Any) -> Any:
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if isinstance(value, tuple | list):
            return [plain(v) for v in value]
        return value

    return plain(config)


def from_dict(cls: type[T], data: Any, *, where: str = "config") -> T:
    """Build config ``cls`` from a dict, refusing unknown keys and wrong types.

    Missing keys take their defaults. Numbers are checked to be finite.

    Raises
    ------
    InputError
        Naming the key and the value that is wrong.
    """
    if not isinstance(data, dict):
        raise InputError(where, data, "must be a JSON object")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise InputError(f"{where}.{unknown[0]}", data[unknown[0]], "unknown field")
    values = {}
    for name, raw in data.items():
        values[name] = _coerce(hints[name], raw, f"{where}.{name}")
    try:
        return cls(**values)
    except InputError:
        raise
    except (TypeError, ValueError) as error:
        raise InputError(where, data, str(error)) from None


def _coerce(hint: Any, raw: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        if raw is None:
            return None
        return _coerce(options[0], raw, where)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(raw, list | tuple):
            raise InputError(where, raw, "must be a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(args[0], v, f"{where}[{i}]") for i, v in enumerate(raw))
        if len(raw) != len(args):
            raise InputError(where, raw, f"must have {len(args)} elements")
        pairs = enumerate(zip(args, raw, strict=True))
        return tuple(_coerce(a, v, f"{where}[{i}]") for i, (a, v) in pairs)
    if hint is bool:
        if not isinstance(raw, bool):
            raise InputError(where, raw, "must be true or false")
        return raw
    if hint is int:
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise InputError(where, raw, "must be an integer")
        return raw
    if hint is float:
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise InputError(where, raw, "must be a number")
        if not math.isfinite(raw):
            raise InputError(where, raw, "must be finite")
        return float(raw)
    if hint is str:
        if not isinstance(raw, str):
            raise InputError(where, raw, "must be a string")
        return raw
    return raw
