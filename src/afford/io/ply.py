"""PLY point clouds (ASCII and binary): a small reader of our own.

Why not ``plyfile``: it is well kept but GPL-3, which an MIT package should not make a
dependency of; the format's header is short and only the ``vertex`` element is needed
(docs/io.md). The tests check this reader against files ``plyfile`` writes.
"""

from __future__ import annotations

import dataclasses
import os
import re
from pathlib import Path

import numpy as np

from afford.errors import InputError

__all__ = ["PLY_TYPES", "read_ply"]

#: The most header bytes of a PLY file.
MAX_HEADER_BYTES = 1 << 20

#: PLY scalar types and their NumPy codes (both spellings of the specification).
PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
_PLY_FORMATS = {"ascii": "", "binary_little_endian": "<", "binary_big_endian": ">"}
_END_HEADER = re.compile(rb"^end_header[ \t]*\r?$", re.MULTILINE)


@dataclasses.dataclass
class _PlyElement:
    name: str
    count: int
    properties: list[tuple[str, str]]  # (name, numpy code)
    has_list: bool


def _ply_header(data: bytes, *, field: str, where: str) -> tuple[str, list[_PlyElement], int]:
    """(format, elements, data offset) of a PLY file's bytes."""
    if not data.startswith((b"ply\n", b"ply\r\n")):
        raise InputError(field, where, "is not a PLY file (its first line is not 'ply')")
    # The line that is 'end_header', not the first bytes that are (a comment may hold them).
    found = _END_HEADER.search(data, 0, MAX_HEADER_BYTES)
    if found is None:
        raise InputError(field, where, "has no 'end_header' line in its first 1 MiB")
    end = found.start()
    offset = min(found.end() + 1, len(data))
    lines = data[:end].decode("ascii", errors="replace").splitlines()
    fmt = None
    elements: list[_PlyElement] = []
    for number, line in enumerate(lines[1:], start=2):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue

        def bad(reason: str, number: int = number, line: str = line) -> InputError:
            return InputError(field, where, f"PLY header line {number} {line!r}: {reason}")

        if words[0] == "format":
            if len(words) != 3 or words[1] not in _PLY_FORMATS or words[2] != "1.0":
                raise bad("must be 'format ascii|binary_little_endian|binary_big_endian 1.0'")
            fmt = words[1]
        elif words[0] == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise bad("must be 'element NAME COUNT'")
            if any(e.name == words[1] for e in elements):
                raise bad(f"element {words[1]!r} is declared twice")
            elements.append(_PlyElement(words[1], int(words[2]), [], False))
        elif words[0] == "property":
            if not elements:
                raise bad("a property before any element")
            element = elements[-1]
            if len(words) >= 3 and any(name == words[-1] for name, _ in element.properties):
                raise bad(f"property {words[-1]!r} of element {element.name!r} is named twice")
            if len(words) == 5 and words[1] == "list":
                if words[2] not in PLY_TYPES or words[3] not in PLY_TYPES:
                    raise bad(f"unknown type; PLY types are {', '.join(PLY_TYPES)}")
                element.has_list = True
                element.properties.append((words[4], "list"))
            elif len(words) == 3:
                if words[1] not in PLY_TYPES:
                    raise bad(f"unknown type {words[1]!r}; PLY types are {', '.join(PLY_TYPES)}")
                element.properties.append((words[2], PLY_TYPES[words[1]]))
            else:
                raise bad("must be 'property TYPE NAME' or 'property list TYPE TYPE NAME'")
        else:
            raise bad("unknown keyword")
    if fmt is None:
        raise InputError(field, where, "PLY header has no 'format' line")
    return fmt, elements, offset


def read_ply(path: str | os.PathLike, *, field: str = "INPUT") -> tuple[np.ndarray, str]:
    """The vertices of a PLY file (ASCII or binary) as a structured array, and its format
    (``"ply ascii"``, ``"ply binary_little_endian"``, ...); clouds are read from it by
    :func:`afford.io.clouds.read_cloud`.

    Elements before ``vertex`` are skipped (in a binary file only if they have no list
    property); a list property inside ``vertex`` is refused.

    Raises
    ------
    InputError
        Not PLY, a malformed header, no ``vertex`` element, fewer data than the header promises.
    """
    path = Path(path)
    where = str(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise InputError(field, where, f"cannot be read ({error.strerror})") from None
    fmt, elements, offset = _ply_header(data, field=field, where=where)
    names = [e.name for e in elements]
    if "vertex" not in names:
        raise InputError(field, where, f"PLY has no 'vertex' element (elements: {names})")
    index = names.index("vertex")
    vertex = elements[index]
    if vertex.has_list:
        raise InputError(field, where, "PLY vertex element has a list property (not supported)")
    if not vertex.properties:
        raise InputError(field, where, "PLY vertex element has no property (a cloud needs x, y, z)")
    order = _PLY_FORMATS[fmt]
    dtype = np.dtype([(name, order + code) for name, code in vertex.properties])
    if fmt == "ascii":
        array = _ply_ascii(data[offset:], elements[:index], vertex, dtype, field, where)
    else:
        for element in elements[:index]:
            if element.has_list:
                raise InputError(
                    field,
                    where,
                    f"binary PLY: element {element.name!r} before the vertices "
                    "has a list property (not supported)",
                )
            size = np.dtype([(n, order + c) for n, c in element.properties]).itemsize
            offset += element.count * size
        needed = vertex.count * dtype.itemsize
        if offset + needed > len(data):
            raise InputError(
                field,
                where,
                f"is truncated: {vertex.count} vertices need {needed} bytes, "
                f"{max(len(data) - offset, 0)} are there",
            )
        array = np.frombuffer(data, dtype=dtype, count=vertex.count, offset=offset)
    return array, f"ply {fmt}"


def _ply_ascii(
    body: bytes,
    before: list[_PlyElement],
    vertex: _PlyElement,
    dtype: np.dtype,
    field: str,
    where: str,
) -> np.ndarray:
    skip = sum(e.count for e in before)
    lines = body.split(b"\n", skip + vertex.count)
    rows = lines[skip : skip + vertex.count]
    if len(rows) < vertex.count or (rows and not rows[-1].strip()):
        raise InputError(field, where, f"is truncated: fewer than {vertex.count} vertex lines")
    width = len(dtype.names)
    try:
        values = np.array(b" ".join(rows).split(), dtype=np.float64)
    except ValueError:
        raise InputError(
            field, where, "PLY vertex lines hold something other than numbers"
        ) from None
    if values.size != vertex.count * width:
        raise InputError(
            field, where, f"PLY vertex lines must hold {width} values each ({values.size} in all)"
        )
    values = values.reshape(vertex.count, width)
    array = np.empty(vertex.count, dtype=dtype)
    for i, name in enumerate(dtype.names):
        array[name] = values[:, i]
    return array
