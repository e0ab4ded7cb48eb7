"""PCD point clouds (ASCII, binary, binary_compressed): the header checked whole, then read by
``pypcd4`` (BSD-3).

``pypcd4`` validates each header line's own type (a positive SIZE, a TYPE of ``F``/``U``/``I``)
but not the lines against each other: ``SIZE 4 4`` beside ``FIELDS x y z`` reaches an
``IndexError`` deep in its reader, ``TYPE F`` with ``SIZE 2`` a ``KeyError``. So the header is
checked here first, in one pass, before any data is read: every keyword known and given once,
every list (SIZE, TYPE, COUNT) as long as FIELDS, every (TYPE, SIZE) pair a number type, the
field names distinct, x / y / z single floats, POINTS = WIDTH x HEIGHT, and the claimed data
against the file's size (a header claiming 10^12 points would otherwise be allocated). What
``pypcd4`` then reads is checked once more: an ASCII body must hold POINTS rows.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from afford.errors import InputError

__all__ = ["PCD_KEYWORDS", "PcdHeader", "check_pcd_header", "read_pcd_points"]

#: The most header bytes of a PCD file.
MAX_HEADER_BYTES = 1 << 20
#: The header's keywords, in the specification's order (PCD v0.7).
PCD_KEYWORDS = (
    "VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"
)  # fmt: skip
_REQUIRED = ("FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA")
#: The number types of PCD: (TYPE, SIZE) -> NumPy code.
_TYPES = {
    ("F", 4): "f4", ("F", 8): "f8",
    ("U", 1): "u1", ("U", 2): "u2", ("U", 4): "u4", ("U", 8): "u8",
    ("I", 1): "i1", ("I", 2): "i2", ("I", 4): "i4", ("I", 8): "i8",
}  # fmt: skip
_ENCODINGS = ("ascii", "binary", "binary_compressed", "binaryscompressed")
#: A field's name: what pypcd4's header pattern reads whole.
_NAME = re.compile(r"[A-Za-z0-9_.\-]+")
#: The most values one field may hold per point (COUNT); PCL's own files stay far below.
MAX_COUNT = 1 << 16


class PcdHeader:
    """A PCD header checked whole (:func:`check_pcd_header`).

    Attributes
    ----------
    fields : tuple of str
    dtype : numpy.dtype
        One point's record (little-endian, as PCD stores it; a COUNT > 1 is a sub-array).
    width, height, points : int
    encoding : str
        ``"ascii"``, ``"binary"`` or ``"binary_compressed"``.
    start : int
        The offset of the data after the DATA line.
    """

    def __init__(self, fields, dtype, width, height, points, encoding, start) -> None:
        self.fields = tuple(fields)
        self.dtype = dtype
        self.width, self.height, self.points = width, height, points
        self.encoding = "binary_compressed" if encoding == "binaryscompressed" else encoding
        self.start = start


def _header_lines(handle, bad) -> tuple[dict[str, list[str]], int]:
    """The header's values by keyword (comments skipped), and the offset of the data.

    A keyword is checked as its line is read (known, uppercase, not given before), so that a
    wrong one is named rather than the DATA line it pushed too far down.
    """
    header: dict[str, list[str]] = {}
    read = 0
    while True:
        raw = handle.readline(MAX_HEADER_BYTES)
        read += len(raw)
        if not raw or read > MAX_HEADER_BYTES:
            raise bad("PCD header has no DATA line")
        line = raw.decode("ascii", errors="replace").strip()
        if not line or line.startswith("#"):
            continue
        keyword, *values = line.split()
        if keyword not in PCD_KEYWORDS:
            raise bad(
                f"malformed PCD header: unknown keyword {keyword!r} (PCD v0.7 has "
                f"{', '.join(PCD_KEYWORDS)})"
            )
        if keyword in header:
            raise bad(f"malformed PCD header: {keyword} is given twice")
        header[keyword] = values
        if keyword == "DATA":
            return header, handle.tell()


def _integers(keyword: str, values: list[str], bad, *, low: int) -> list[int]:
    try:
        numbers = [int(v) for v in values]
    except ValueError:
        numbers = []
    if not numbers or any(n < low for n in numbers):
        raise bad(f"malformed PCD header: {keyword} {' '.join(values)!r} must be integers >= {low}")
    return numbers


def check_pcd_header(handle, size: int, *, field: str, where: str) -> PcdHeader:
    """Read and check a PCD header from the binary file ``handle`` (``size``: the file's bytes).

    Raises
    ------
    InputError
        Naming ``field`` and ``where``: an unknown, lowercase or repeated keyword, a missing one,
        a list whose length differs from FIELDS', a (TYPE, SIZE) that is no number type, a field
        named twice, x / y / z not single floats, POINTS not WIDTH x HEIGHT, an unknown DATA
        encoding, or more data claimed than the file holds.
    """

    def bad(reason: str) -> InputError:
        return InputError(field, where, reason)

    def malformed(reason: str) -> InputError:
        return InputError(field, where, f"malformed PCD header: {reason}")

    header, start = _header_lines(handle, bad)
    missing = [k for k in _REQUIRED if k not in header]
    if missing:
        raise malformed(f"no {', '.join(missing)} line")
    fields = header["FIELDS"]
    if not fields:
        raise malformed("FIELDS names no field")
    n = len(fields)
    sizes = _integers("SIZE", header["SIZE"], bad, low=1)
    counts = _integers("COUNT", header.get("COUNT", ["1"] * n), bad, low=1)
    kinds = header["TYPE"]
    for keyword, values in (("SIZE", sizes), ("TYPE", kinds), ("COUNT", counts)):
        if len(values) != n:
            raise malformed(f"{keyword} has {len(values)} values for {n} FIELDS")
    if "VERSION" in header and header["VERSION"] not in (["0.7"], [".7"]):
        raise malformed(f"VERSION {' '.join(header['VERSION'])!r} is not 0.7")
    if "VIEWPOINT" in header and len(header["VIEWPOINT"]) != 7:
        raise malformed("VIEWPOINT must hold 7 numbers (tx ty tz qw qx qy qz)")
    odd = next((name for name in fields if not _NAME.fullmatch(name)), None)
    if odd is not None:
        # pypcd4's own header pattern would cut the line at such a name, losing fields.
        raise malformed(f"field name {odd!r} is not letters, digits, '_', '.' or '-'")
    named = [name for name in fields if name != "_"]  # "_" marks padding, named by pypcd4
    if len(set(named)) != len(named):
        twice = next(name for name in named if named.count(name) > 1)
        raise malformed(f"field {twice!r} is named twice in FIELDS")
    parts = []
    for name, kind, width, count in zip(fields, kinds, sizes, counts, strict=True):
        code = _TYPES.get((kind, width))
        if code is None:
            raise malformed(
                f"field {name!r} has TYPE {kind} SIZE {width}, no number type "
                "(F 4|8, U 1|2|4|8, I 1|2|4|8)"
            )
        if count > MAX_COUNT:
            raise malformed(f"field {name!r} has COUNT {count} (at most {MAX_COUNT})")
        if name in ("x", "y", "z") and kind != "F":
            raise InputError(
                f"{field} dtype",
                f"{where}: {name} is {np.dtype(code)}",
                "x, y, z must be float32 or float64 metres (an integer cloud's unit is a guess)",
            )
        if name in ("x", "y", "z") and count != 1:
            raise malformed(f"field {name} has COUNT {count}; x, y, z hold one value each")
        parts.append((name, "<" + code, (count,)) if count > 1 else (name, "<" + code))
    missing_xyz = [axis for axis in ("x", "y", "z") if axis not in fields]
    if missing_xyz:
        raise bad(f"a cloud needs fields x, y, z (fields: {', '.join(fields)})")
    (width,) = _integers("WIDTH", header["WIDTH"][:1] or [""], bad, low=0)
    (height,) = _integers("HEIGHT", header.get("HEIGHT", ["1"])[:1] or [""], bad, low=0)
    (points,) = _integers("POINTS", header["POINTS"][:1] or [""], bad, low=0)
    for keyword in ("WIDTH", "HEIGHT", "POINTS"):
        if len(header.get(keyword, ["1"])) != 1:
            raise malformed(f"{keyword} must be one integer")
    if points != width * height:
        raise malformed(f"POINTS {points} is not WIDTH x HEIGHT {width} x {height}")
    encoding = " ".join(header["DATA"])
    if encoding not in _ENCODINGS:
        raise malformed(f"DATA {encoding!r} is not ascii, binary or binary_compressed")
    # Padding fields get unique names here, as pypcd4 gives them its own.
    dtype = np.dtype([(f"_{i}", *p[1:]) if p[0] == "_" else p for i, p in enumerate(parts)])
    result = PcdHeader(fields, dtype, width, height, points, encoding, start)
    _check_sizes(handle, result, size - start, bad)
    return result


def _check_sizes(handle, header: PcdHeader, size: int, bad) -> None:
    """Refuse a body shorter than the header claims (before anything is allocated)."""
    need = header.points * header.dtype.itemsize
    if header.encoding == "binary" and need > size:
        raise bad(f"is truncated: {header.points} points need {need} bytes, {size} are there")
    if header.encoding == "binary_compressed" and header.points:
        handle.seek(header.start)
        sizes = handle.read(8)
        if len(sizes) < 8:
            raise bad("is truncated: no compressed sizes after DATA")
        compressed, uncompressed = (int(v) for v in np.frombuffer(sizes, "<u4"))
        if compressed > size - 8 or uncompressed != need:
            raise bad(
                f"compressed sizes ({compressed}, {uncompressed}) disagree with the header or "
                "the file"
            )
    # An ASCII point takes at least two bytes per value (a digit and a separator).
    values = sum(int(np.prod(header.dtype[i].shape or (1,))) for i in range(len(header.fields)))
    if header.encoding == "ascii" and header.points * values * 2 > size + 1:
        raise bad(f"is truncated: {header.points} points of {values} values in {size} bytes")


def read_pcd_points(
    path: str | os.PathLike, *, field: str = "INPUT"
) -> tuple[np.ndarray, PcdHeader]:
    """A PCD file's records (a structured array of the header's fields) and its header.

    Raises
    ------
    InputError
        ``pypcd4`` missing, a header :func:`check_pcd_header` refuses, a body that does not
        decode into POINTS records.
    """
    try:
        from pypcd4 import PointCloud
    except ImportError:
        raise InputError(
            field, str(path), "reading .pcd needs pypcd4: pip install 'afford[sensors]'"
        ) from None
    path = Path(path)
    where = str(path)
    try:
        with path.open("rb") as handle:
            header = check_pcd_header(
                handle, os.fstat(handle.fileno()).st_size, field=field, where=where
            )
            handle.seek(0)
            cloud = PointCloud.from_fileobj(handle)
    except OSError as error:
        raise InputError(field, where, f"cannot be read ({error.strerror})") from None
    except InputError:
        raise
    except Exception as error:  # noqa: BLE001 - pypcd4's own failures on a body it cannot decode
        # The header is checked, so what is left is the body: a corrupt LZF block (pypcd4
        # then fails with a TypeError or RuntimeError), ASCII rows of the wrong width (NumPy's
        # ValueError); each is the file's fault, named in one line.
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise InputError(field, where, f"PCD data cannot be decoded ({reason})") from None
    records = np.atleast_1d(cloud.pc_data)
    if records.shape[0] != header.points:
        raise InputError(
            field,
            where,
            f"PCD data holds {records.shape[0]} points; its header says {header.points}",
        )
    return records, header
