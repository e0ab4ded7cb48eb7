"""Errors named as the user typed them: a library field (``n_scenes``) becomes its flag.

The domain names the fields of its own data (``sampler``, ``seed``, ``n_relevant``); a command
knows which flag fed each field, and renames the field of an :class:`~afford.errors.InputError`
that comes out of the call it made.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager

from afford.errors import InputError

__all__ = ["SCENE_FIELDS", "TYPED", "command_of", "field_head", "named_as_flags", "typed_field"]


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


#: A scene file's top-level fields: an error inside the file names them, under the file's name.
#: (:class:`afford.sim.scene.Scene`'s fields and the file's ``format_version``; a test keeps
#: them in step.)
SCENE_FIELDS = ("objects", "name", "sampler", "params", "room", "start", "format_version")


def _scene(name: str) -> dict[str, str]:
    """The scene file as ``name`` (SCENE, --scene), a value inside it as ``name objects[0]``."""
    return {"scene": name, **{field: f"{name} {field}" for field in SCENE_FIELDS}}


#: Per command, what the library calls an input (the head of an error's field) -> the argument
#: or option the user typed it as (``afford COMMAND --help`` shows them). The library names its
#: own data (a model file is ``model``, a dataset ``dataset``) whichever flag fed it; the CLI
#: prints every error under the name the user knows. tests/commands/test_flag_names.py walks
#: the commands and checks every message's head is one of the command's own names.
TYPED: dict[str, dict[str, str]] = {
    "simulate": _scene("SCENE"),
    "scan": _scene("SCENE"),
    "features": {"range image": "RANGE", "grid_size": "--grid"},
    "info": {"dataset": "PATH"},
    "learn": {"dataset": "DATA", "model": "--out"},
    "evaluate": {"model": "MODEL", "dataset": "DATA"},
    "predict": {"model": "MODEL", "range image": "INPUT", "RANGE": "INPUT"},
    "convert": {"model": "--model", "range image": "INPUT", "RANGE": "INPUT"},
    "live": {"model": "MODEL"},
    "navigate": {"model": "--model", **_scene("--scene")},
    "sensor info": {"sensor": "NAME"},
}


def command_of(argv: list[str]) -> str:
    """The command an argv runs: its first word, with a group's sub-command (``sensor info``).

    Options before the command (none exist at the root but ``--help``) are skipped.
    """
    words = [arg for arg in argv if not arg.startswith("-")]
    if not words:
        return ""
    if words[0] == "sensor" and len(words) > 1:
        return f"sensor {words[1]}"
    return words[0]


def typed_field(field: str, command: str) -> str:
    """``field`` with its head renamed to what ``command``'s user typed (:data:`TYPED`).

    The head is the longest name of the table that the field starts with, followed by its end,
    a space, a ``.`` or a ``[``: ``"model"`` and ``"range image dtype"`` are renamed,
    ``"modelling"`` is not.
    """
    names = TYPED.get(command, {})
    for name in sorted(names, key=len, reverse=True):
        rest = field[len(name) :]
        if field.startswith(name) and (not rest or rest[0] in " .["):
            target = names[name]
            if target.endswith(f" {name}"):  # a field of a file, under the file's name
                return f"{target[: -len(name)]}{field}"
            rest = rest.lstrip(". ")
            return target + (f" {rest}" if rest and rest[0] != "[" else rest)
    return field
