"""Errors named as the user typed them: a library field (``n_scenes``) becomes its flag.

The domain names the fields of its own data (``sampler``, ``seed``, ``n_relevant``); a command
knows which flag fed each field, and renames the field of an :class:`~afford.errors.InputError`
that comes out of the call it made.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager

from afford.errors import InputError

__all__ = ["field_head", "named_as_flags"]


def field_head(field: str) -> str:
    """The first part of an error's field path, spelled as a Python name.

    ``"n_iterations"``, ``"--n-scenes"`` and ``"n_scenes[0].x"`` all give ``"n_scenes"``-style
    names (the part before any ``.`` or ``[``, without leading dashes, ``-`` read as ``_``).
    """
    head = field.split(".", 1)[0].split("[", 1)[0]
    return head.removeprefix("--").replace("-", "_")


@contextmanager
def named_as_flags(flags: Mapping[str, str]) -> Iterator[None]:
    """Rename the field of an :class:`InputError` raised inside to its flag.

    Parameters
    ----------
    flags : mapping of str to str
        Field name (``"n_scenes"``) -> flag (``"--scenes"``); the rest of a path follows the
        flag (``params.x_range_m`` -> ``--param x_range_m``). A field path whose head is not a
        key, and any subclass of InputError (it may carry more than the three parts), pass
        through unchanged.

    Raises
    ------
    InputError
        ``"--flag: reason (got value)"`` for a mapped field.
    """
    try:
        yield
    except InputError as error:
        flag = flags.get(field_head(error.field))
        if flag is None or type(error) is not InputError:
            raise
        # What follows the head stays: ``params.x_range_m`` -> ``--param x_range_m``.
        rest = error.field[len(error.field.split(".", 1)[0].split("[", 1)[0]) :].lstrip(".")
        field = f"{flag} {rest}" if rest else flag
        raise InputError(field, error.value, error.reason) from None
