"""Every output of a command checked before any work and any write, and the seed flags.

A command that fails after its work (a fit of minutes, an episode) or after writing one of its
outputs leaves the user with nothing or with half a result. :func:`check_outputs` refuses, up
front, an output that exists (without ``--overwrite``), whose folder is missing or not writable,
a picture whose extension matplotlib cannot write, and two outputs at one path or one inside
another, whether the outputs are files or folders (a bag's ``--png``).
:func:`check_seed` refuses a seed out of range naming its flag.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Collection, Mapping
from pathlib import Path

from afford._files import check_writable, folder_refuses_writes
from afford.errors import InputError

__all__ = [
    "PICTURE_FLAGS",
    "check_distinct",
    "check_outputs",
    "check_writable_folder",
    "picture_formats",
    "check_seed",
]

#: The flags whose files are pictures (saved with matplotlib, format from the extension).
PICTURE_FLAGS = frozenset({"--png"})


def picture_formats() -> list[str]:
    """The extensions matplotlib's ``savefig`` writes (``png``, ``pdf``, ``svg``, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def check_writable_folder(path: str | os.PathLike, *, field: str) -> None:
    """Refuse ``path`` if no file can be created in its folder (read-only, no permission)."""
    path = Path(path)
    reason = folder_refuses_writes(path.parent if str(path.parent) else Path("."))
    if reason == "permission denied":
        raise InputError(field, str(path), "its folder is not writable")
    if reason is not None:
        raise InputError(field, str(path), f"its folder is not writable ({reason})")


def check_outputs(
    outputs: Mapping[str, str | os.PathLike | None],
    *,
    overwrite: bool = False,
    pictures: Collection[str] = PICTURE_FLAGS,
    folders: Mapping[str, Callable[[str | os.PathLike], Path]] | None = None,
) -> dict[str, Path]:
    """Check every output of a command before it works or writes anything.

    Parameters
    ----------
    outputs : mapping of flag to path or None
        E.g. ``{"--out": "scene.json", "--png": None}``; ``None`` is an output not asked for.
    overwrite : bool
        Whether existing files may be replaced.
    pictures : collection of str
        The flags whose files are pictures: their extension must be one matplotlib writes.
    folders : mapping of flag to callable, optional
        The flags whose outputs are folders (a bag's ``--png``), each with its own check:
        ``check(path)`` returns the path or raises :class:`InputError`.

    Returns
    -------
    dict of flag to Path
        The outputs asked for.

    Raises
    ------
    InputError
        Naming the flag and the path: two outputs are one path, or one lies inside another
        (checked first, as it holds whatever is on disk); it exists (without ``overwrite``), its
        folder does not exist or is not writable, its extension is not a picture format, or a
        folder's own check refuses it.
    """
    folders = folders or {}
    asked = {field: Path(target) for field, target in outputs.items() if target is not None}
    check_distinct(asked)
    for field, path in asked.items():
        if field in folders:
            asked[field] = folders[field](path)
            continue
        check_writable(path, overwrite=overwrite, field=field)
        if field in pictures:
            suffix = path.suffix.lstrip(".").lower()
            formats = picture_formats()
            if suffix and suffix not in formats:
                raise InputError(
                    field, str(path), f"is not a picture format; use one of {', '.join(formats)}"
                )
        check_writable_folder(path, field=field)
    return asked


def check_distinct(outputs: Mapping[str, str | os.PathLike]) -> None:
    """Refuse two outputs at one path, or one inside another (a folder output is replaced
    whole, so a file written into it first would be lost; a file output cannot hold one).

    Raises
    ------
    InputError
        Naming the later flag, its path and the flag it clashes with.
    """
    seen: dict[Path, str] = {}
    for field, target in outputs.items():
        resolved = Path(target).resolve()
        for other, flag in seen.items():
            if resolved == other:
                raise InputError(field, str(target), f"must differ from {flag}")
            if resolved.is_relative_to(other):
                raise InputError(field, str(target), f"must not lie inside {flag}")
            if other.is_relative_to(resolved):
                raise InputError(field, str(target), f"must not hold {flag} ({other.name})")
        seen[resolved] = field


def check_seed(seed: object, *, field: str = "--seed", below: int | None = None) -> int:
    """A seed as an int in ``[0, below)`` (no upper bound when ``below`` is None).

    Raises
    ------
    InputError
        Naming ``field``.
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(field, seed, "must be an integer >= 0")
    if below is not None and seed >= below:
        raise InputError(field, seed, f"must be < {below}")
    return seed
