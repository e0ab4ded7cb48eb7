"""``--param key=value`` strings of the command line as typed sampler parameters.

Each value is converted by the type of the sampler parameter it names (the field types of
:mod:`afford.sim.samplers.params`), through pydantic's lax mode: integers, numbers,
``true``/``false`` (also ``yes``/``no``, ``on``/``off``, ``1``/``0``), pairs as ``low,high``
(``x_range_m=0.4,1.2``) and lists as ``a,b,c`` (``types=box,sphere``). The result is checked
again, whole, when the sampler resolves its parameters.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Sequence
from typing import Annotated, Any

from pydantic import TypeAdapter, ValidationError

from afford.errors import InputError
from afford.sim.samplers import get_sampler
from afford.validation import as_input_error

__all__ = ["parse_sampler_params", "split_key_value"]


def split_key_value(item: Any, field: str = "--param") -> tuple[str, str]:
    """``"key=value"`` as ``("key", "value")``, the key stripped.

    Raises
    ------
    InputError
        If ``item`` is not a string holding ``=`` after a non-empty key (field ``field``).
    """
    if not isinstance(item, str) or "=" not in item:
        raise InputError(field, item, "must be key=value")
    key, text = item.split("=", 1)
    if not key.strip():
        raise InputError(field, item, "must be key=value")
    return key.strip(), text


def _is_sequence(hint: Any) -> bool:
    """Whether a field's type is a tuple (its value is written ``a,b,...``)."""
    if typing.get_origin(hint) is Annotated:
        hint = typing.get_args(hint)[0]
    return typing.get_origin(hint) is tuple


def parse_sampler_params(items: Sequence[str], sampler: str) -> dict[str, Any]:
    """Turn ``["key=value", ...]`` into typed overrides of ``sampler``'s parameters.

    Parameters
    ----------
    items : sequence of str
        ``key=value`` strings, e.g. from ``--param`` (``afford scene``, ``afford explore``).
    sampler : str
        A key of :data:`afford.sim.samplers.SAMPLERS`.

    Returns
    -------
    dict
        Parameter name -> value of the field's type (tuples for pairs and lists).

    Raises
    ------
    InputError
        For a malformed item or an unknown parameter (field ``--param``), an unknown sampler
        (field ``sampler``), or a value that does not convert (field ``--param <key>``).
    """
    params = get_sampler(sampler).params
    hints = typing.get_type_hints(params, include_extras=True)
    names = [f.name for f in dataclasses.fields(params)]
    out: dict[str, Any] = {}
    for item in items:
        key, text = split_key_value(item)
        if key not in names:
            raise InputError(
                "--param",
                key,
                f"unknown parameter of sampler {sampler!r}; known: {', '.join(names)}",
            )
        hint = hints[key]
        raw: Any = text.strip()
        if _is_sequence(hint):
            raw = [part.strip() for part in text.split(",") if part.strip()]
        try:
            # Lax: the strings of the command line convert by the field's type.
            out[key] = TypeAdapter(hint).validate_python(raw, strict=False)
        except ValidationError as error:
            raise as_input_error(error, f"--param {key}", raw) from None
    return out
