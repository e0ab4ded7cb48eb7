"""Point-cloud files: ``.npy`` / ``.npz`` arrays, PLY (ASCII and binary), PCD (ASCII, binary,
binary_compressed), read into (N, 3) float points in the sensor frame.

Readers (docs/io.md says why):

* ``.npy`` / ``.npz``: NumPy, after the header is read by :func:`afford.io.npy.read_npy_header`
  (nothing is allocated or unpickled before the dtype and shape are checked: an object dtype
  is refused, a claimed size larger than the file too);
* PLY: a small reader of our own (:func:`afford.io.ply.read_ply`; the well-kept ``plyfile`` is
  GPL-3, which an MIT package should not make a dependency of);
* PCD: ``pypcd4`` (BSD-3), after :mod:`afford.io.pcd` has checked its header whole (every line
  against every other, and the claimed sizes against the file).

Every reader needs fields ``x``, ``y``, ``z`` of float32 or float64 (an integer cloud's unit
would be a guess) and refuses anything else with one :class:`afford.errors.InputError`.
"""

from __future__ import annotations

import dataclasses
import math
import os
import zipfile
from pathlib import Path

import numpy as np

from afford.errors import InputError
from afford.io.npy import ZIP_MAGIC, NpyHeader, read_npy_header
from afford.io.pcd import read_pcd_points
from afford.io.ply import read_ply

__all__ = [
    "CLOUD_SUFFIXES",
    "LoadedCloud",
    "read_cloud",
    "read_npy_header_checked",
    "xyz_from_structured",
    "read_pcd",
]

#: File suffixes :func:`read_cloud` reads.
CLOUD_SUFFIXES = (".npy", ".npz", ".ply", ".pcd")


@dataclasses.dataclass(frozen=True)
class LoadedCloud:
    """A point cloud read from a file.

    Attributes
    ----------
    points : ndarray, shape (N, 3), float32 or float64
        x, y, z in the file's frame (metres, taken as the sensor frame).
    shape : tuple of int
        ``(N,)``, or ``(H, W)`` for an organised cloud.
    fields : tuple of str
        Every field the file holds (``("x", "y", "z")`` for a plain array).
    format : str
        ``"npy"``, ``"npz"``, ``"ply ascii"``, ``"ply binary_little_endian"``, ``"pcd binary"``...
    """

    points: np.ndarray
    shape: tuple[int, ...]
    fields: tuple[str, ...]
    format: str


def xyz_from_structured(array: np.ndarray, *, field: str, where: object) -> np.ndarray:
    """The (N, 3) points of a structured array with fields ``x``, ``y``, ``z``.

    The result has the fields' float dtype (float64 if they differ).

    Raises
    ------
    InputError
        A field missing, or not float32 / float64.
    """
    names = array.dtype.names or ()
    missing = [axis for axis in ("x", "y", "z") if axis not in names]
    if missing:
        raise InputError(
            field,
            where,
            f"a cloud needs fields x, y, z; missing {', '.join(missing)} (fields: "
            f"{', '.join(names) or 'none'})",
        )
    kinds = [array.dtype[axis] for axis in ("x", "y", "z")]
    for axis, kind in zip(("x", "y", "z"), kinds, strict=True):
        if kind.shape or kind.base.newbyteorder("=") not in (np.float32, np.float64):
            raise InputError(
                f"{field} dtype",
                f"{where}: {axis} is {kind}",
                "x, y, z must be float32 or float64 metres (an integer cloud's unit is a guess)",
            )
    dtype = np.result_type(*(kind.newbyteorder("=") for kind in kinds))
    out = np.empty(array.shape + (3,), dtype=dtype)
    for i, axis in enumerate(("x", "y", "z")):
        out[..., i] = array[axis]
    return out.reshape(-1, 3)


def read_npy_header_checked(path: Path, *, field: str) -> NpyHeader:
    """The ``.npy`` header of ``path``, refused if it holds objects or claims more data than
    the file has (nothing else is read).

    Raises
    ------
    InputError
        Not a ``.npy`` file (an ``.npz`` is named as such), objects, a claimed size beyond the
        file's.
    """
    try:
        with path.open("rb") as handle:
            if handle.read(len(ZIP_MAGIC)) == ZIP_MAGIC:
                raise InputError(field, str(path), "is an .npz archive, not one .npy array")
            handle.seek(0)
            header = read_npy_header(handle)
    except (OSError, ValueError, EOFError) as error:
        if isinstance(error, InputError):
            raise
        raise InputError(field, str(path), f"is not a readable .npy array ({error})") from None
    _check_header(header, path.stat().st_size, field=field, where=str(path))
    return header


def _check_header(header: NpyHeader, size: int, *, field: str, where: str) -> None:
    if header.dtype.hasobject:
        raise InputError(field, where, "holds Python objects (refused without unpickling)")
    if header.nbytes > size - header.offset:
        raise InputError(
            field,
            where,
            f"claims shape {header.shape} of {header.dtype} ({header.nbytes} bytes), more than "
            f"the file holds",
        )


def _cloud_from_array(array: np.ndarray, *, field: str, where: str, fmt: str) -> LoadedCloud:
    if array.dtype.names:
        points = xyz_from_structured(array, field=field, where=where)
        return LoadedCloud(points, tuple(array.shape), tuple(array.dtype.names), fmt)
    if array.ndim in (2, 3) and array.shape[-1] == 3:
        if array.dtype.newbyteorder("=") not in (np.float32, np.float64):
            raise InputError(
                f"{field} dtype",
                f"{where}: {array.dtype}",
                "x, y, z must be float32 or float64 metres (an integer cloud's unit is a guess)",
            )
        points = np.ascontiguousarray(array.reshape(-1, 3), dtype=array.dtype.newbyteorder("="))
        return LoadedCloud(points, tuple(array.shape[:-1]), ("x", "y", "z"), fmt)
    raise InputError(
        field,
        where,
        f"holds an array of shape {array.shape}, not a cloud (N, 3), (H, W, 3) or a "
        "structured array with fields x, y, z",
    )


def _read_npy(path: Path, *, field: str) -> LoadedCloud:
    read_npy_header_checked(path, field=field)
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as error:
        raise InputError(field, str(path), f"is not a readable .npy array ({error})") from None
    return _cloud_from_array(array, field=field, where=str(path), fmt="npy")


def _read_npz(path: Path, *, field: str) -> LoadedCloud:
    """An ``.npz`` of one array, of a member ``points``, or of members ``x``, ``y``, ``z``."""
    where = str(path)
    try:
        with zipfile.ZipFile(path) as archive:
            members = {
                name.removesuffix(".npy"): info
                for name, info in ((i.filename, i) for i in archive.infolist())
            }
            if "points" in members:
                chosen = ["points"]
            elif len(members) == 1:
                chosen = list(members)
            elif {"x", "y", "z"} <= set(members):
                chosen = ["x", "y", "z"]
            else:
                raise InputError(
                    field,
                    where,
                    f"holds {sorted(members)}; a cloud .npz holds one array, 'points', or "
                    "'x', 'y', 'z'",
                )
            arrays = []
            for name in chosen:
                info = members[name]
                with archive.open(info) as handle:
                    header = read_npy_header(handle)
                _check_header(header, info.file_size, field=field, where=f"{where}[{name}]")
                with archive.open(info) as handle:
                    arrays.append(np.lib.format.read_array(handle, allow_pickle=False))
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as error:
        if isinstance(error, InputError):
            raise
        raise InputError(field, where, f"is not a readable .npz archive ({error})") from None
    if len(arrays) == 3:
        shapes = {a.shape for a in arrays}
        if len(shapes) != 1 or any(a.dtype.names for a in arrays):
            raise InputError(field, where, "members x, y, z must be plain arrays of one shape")
        structured = np.empty(
            arrays[0].shape, [(n, a.dtype) for n, a in zip("xyz", arrays, strict=True)]
        )
        for name, array in zip("xyz", arrays, strict=True):
            structured[name] = array
        return _cloud_from_array(structured, field=field, where=where, fmt="npz")
    return _cloud_from_array(arrays[0], field=field, where=where, fmt="npz")


def _read_ply(path: Path, *, field: str) -> LoadedCloud:
    array, fmt = read_ply(path, field=field)
    points = xyz_from_structured(array, field=field, where=str(path))
    return LoadedCloud(points, tuple(array.shape), tuple(array.dtype.names), fmt)


# -- PCD ----------------------------------------------------------------------------------------


def read_pcd(path: str | os.PathLike, *, field: str = "INPUT") -> LoadedCloud:
    """A PCD file (ASCII, binary or binary_compressed): its header checked whole first
    (:func:`afford.io.pcd.check_pcd_header`), then read by ``pypcd4``.

    Raises
    ------
    InputError
        ``pypcd4`` missing, a header whose lines disagree, no float x/y/z, fewer data than
        claimed, a body that does not decode.
    """
    records, header = read_pcd_points(path, field=field)
    points = xyz_from_structured(records, field=field, where=str(path))
    shape = (header.height, header.width) if header.height > 1 else (header.points,)
    if math.prod(shape) != points.shape[0]:
        shape = (points.shape[0],)
    return LoadedCloud(points, shape, header.fields, f"pcd {header.encoding}")


# -- any ----------------------------------------------------------------------------------------


def read_cloud(path: str | os.PathLike, *, field: str = "INPUT") -> LoadedCloud:
    """A point cloud from a ``.npy``, ``.npz``, ``.ply`` or ``.pcd`` file (by its suffix).

    Raises
    ------
    InputError
        Missing file, unknown suffix, or the format reader's refusal.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(field, str(path), "does not exist or is not a file")
    suffix = path.suffix.lower()
    readers = {".npy": _read_npy, ".npz": _read_npz, ".ply": _read_ply, ".pcd": read_pcd}
    if suffix not in readers:
        raise InputError(field, str(path), f"is not a cloud file ({', '.join(CLOUD_SUFFIXES)})")
    return readers[suffix](path, field=field)
