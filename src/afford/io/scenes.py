"""Scene files: one JSON document of format ``afford.scene``, version 1 (docs/scenes.md).

The one loader and writer of scene files for every command and library function. The document
is :meth:`afford.sim.scene.Scene.to_dict` with the versions of afford and of the packages that
change results added under ``versions``; files written by afford 0.2.0 load to equal scenes.
"""

from __future__ import annotations

import os
from pathlib import Path

from afford._files import atomic_write_json, check_writable
from afford.errors import InputError
from afford.sim.scene import Scene

__all__ = ["load_scene", "save_scene"]


def load_scene(path: str | os.PathLike) -> Scene:
    """Read a scene from a JSON file.

    Parameters
    ----------
    path : str or os.PathLike
        A scene file (``.json``).

    Returns
    -------
    Scene

    Raises
    ------
    InputError
        If the file is missing, unreadable or not JSON (field ``scene``, the value is the path),
        or not a valid scene (the path to the bad value, e.g. ``objects[2].size[1]``).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("scene", str(path), "no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError("scene", str(path), f"cannot read: {error}") from None
    try:
        return Scene.from_json(text)
    except InputError as error:
        if error.field == "scene":  # the file as a whole: name the file, not its first bytes
            raise InputError("scene", str(path), error.reason) from None
        raise


def save_scene(scene: Scene, path: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Write a scene as JSON atomically, with :func:`afford.versions` recorded.

    Parameters
    ----------
    scene : Scene
    path : str or os.PathLike
        The file to write.
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    InputError
        If ``path`` exists and ``overwrite`` is false, or its folder does not exist.
    """
    from afford import versions

    path = check_writable(path, overwrite=overwrite)
    data = scene.to_dict()
    data["versions"] = versions()
    return atomic_write_json(path, data)
