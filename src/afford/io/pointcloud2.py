"""Decoders of ROS sensor messages: PointCloud2 to points, a depth Image to its pixels.

Plain NumPy, no ROS and no ``rosbags`` needed: a message is any object with the fields of the
ROS message (``rosbags`` builds such objects, so do hand-made ``types.SimpleNamespace``). The
bytes are read through strided views (one ``numpy.ndarray`` over the message's buffer per field),
never with a loop over points, so any field layout costs the same: a 100,000-point cloud decodes
in about 2 ms (docs/io_bags.md).

Layouts read:

- **PointCloud2**: fields ``x``, ``y``, ``z`` of FLOAT32 or FLOAT64 (datatypes 7 and 8) at any
  offsets inside ``point_step``, other fields (intensity, ring, time, padding) skipped, rows
  padded (``row_step > width * point_step``), organised (``height > 1``) or not, either byte
  order (``is_bigendian``). Points with a NaN or infinite coordinate (an organised cloud's
  "no return" pixels) are dropped.
- **Image** (REP-118 depth): ``32FC1`` (metres, NaN / inf as the driver wrote them) and
  ``16UC1`` (millimetres, 0 = invalid), rows padded (``step > width * itemsize``), either byte
  order. Returned as stored (no unit conversion), in native byte order.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from afford.errors import InputError

__all__ = [
    "POINTFIELD_DATATYPES",
    "DEPTH_ENCODINGS",
    "decode_pointcloud2",
    "decode_depth_image",
]

#: ``sensor_msgs/PointField`` datatype constants -> (name, NumPy kind and size).
POINTFIELD_DATATYPES: dict[int, tuple[str, str]] = {
    1: ("INT8", "i1"),
    2: ("UINT8", "u1"),
    3: ("INT16", "i2"),
    4: ("UINT16", "u2"),
    5: ("INT32", "i4"),
    6: ("UINT32", "u4"),
    7: ("FLOAT32", "f4"),
    8: ("FLOAT64", "f8"),
}

#: REP-118 depth encodings read -> NumPy kind and size (32FC1 metres, 16UC1 millimetres).
DEPTH_ENCODINGS: dict[str, str] = {"32FC1": "f4", "16UC1": "u2"}

_XYZ = ("x", "y", "z")


def _buffer(data: Any, field: str) -> np.ndarray:
    """The message's ``data`` as a flat uint8 array, without a copy when it already is one."""
    if isinstance(data, np.ndarray):
        if data.dtype != np.uint8 or data.ndim != 1:
            data = np.ascontiguousarray(data).reshape(-1).view(np.uint8)
        return data
    try:
        return np.frombuffer(data, dtype=np.uint8)
    except TypeError:
        raise InputError(field, type(data).__name__, "must be bytes (uint8[])") from None


def _dimension(msg: Any, name: str, where: str) -> int:
    value = getattr(msg, name, None)
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise InputError(f"{where}.{name}", value, "must be an integer >= 0")
    return int(value)


def decode_pointcloud2(msg: Any, *, where: str = "PointCloud2") -> np.ndarray:
    """The finite points of a ``sensor_msgs/PointCloud2`` message, in the message's frame.

    Parameters
    ----------
    msg : object
        With the message's fields: ``height``, ``width``, ``fields`` (each with ``name``,
        ``offset``, ``datatype``, ``count``), ``is_bigendian``, ``point_step``, ``row_step``,
        ``data`` (uint8 array or bytes).
    where : str
        Names the message in errors, e.g. ``"run.bag: /points[3]"`` (file, topic, index).

    Returns
    -------
    ndarray, shape (N, 3), float64
        Metres, ``x, y, z`` in the frame of ``msg.header.frame_id``; row-major order of the
        cloud (row by row for an organised one), points with any non-finite coordinate left out.
        A new array (it does not share the message's buffer).

    Raises
    ------
    InputError
        Naming ``where`` and the field: no ``x``, ``y`` or ``z`` field, one that is not FLOAT32
        or FLOAT64 (integer coordinates are refused, their scale is unknown), a field reaching
        past ``point_step``, ``row_step < width * point_step``, ``data`` shorter than
        ``row_step * height``, an empty cloud, or no finite point.
    """
    height = _dimension(msg, "height", where)
    width = _dimension(msg, "width", where)
    point_step = _dimension(msg, "point_step", where)
    row_step = _dimension(msg, "row_step", where)
    fields = {}
    for field in getattr(msg, "fields", None) or ():
        # The first of a repeated name wins, as in ROS's own sensor_msgs iterators.
        fields.setdefault(str(field.name), field)
    names = sorted(fields)
    missing = [c for c in _XYZ if c not in fields]
    if missing:
        raise InputError(
            f"{where}.fields", names, f"a point cloud needs x, y and z fields; no {missing[0]}"
        )
    order = ">" if getattr(msg, "is_bigendian", False) else "<"
    layouts = []
    for name in _XYZ:
        field = fields[name]
        datatype = int(field.datatype)
        kind = POINTFIELD_DATATYPES.get(datatype, (f"unknown datatype {datatype}", ""))
        if kind[1] not in ("f4", "f8"):
            raise InputError(
                f"{where}.fields[{name!r}].datatype",
                datatype,
                f"{name} is {kind[0]}; x, y, z must be FLOAT32 (7) or FLOAT64 (8)",
            )
        dtype = np.dtype(order + kind[1])
        offset = int(field.offset)
        if offset + dtype.itemsize > point_step:
            raise InputError(
                f"{where}.fields[{name!r}].offset",
                offset,
                f"{name} ({kind[0]}) reaches past point_step {point_step}",
            )
        layouts.append((offset, dtype))
    if height * width == 0:
        raise InputError(f"{where}", f"{width} x {height}", "the point cloud is empty")
    if row_step < width * point_step:
        raise InputError(
            f"{where}.row_step",
            row_step,
            f"must be >= width * point_step = {width} * {point_step}",
        )
    data = _buffer(getattr(msg, "data", b""), f"{where}.data")
    if data.size < row_step * height:
        raise InputError(
            f"{where}.data",
            f"{data.size} bytes",
            f"shorter than row_step * height = {row_step} * {height}",
        )
    points = np.empty((height, width, 3), dtype=np.float64)
    # A signalling NaN (a driver's "no return" bit pattern) warns when widened; it is dropped.
    with np.errstate(invalid="ignore"):
        for axis, (offset, dtype) in enumerate(layouts):
            # A strided view of one coordinate over every point and row: padding inside a
            # point (point_step) and at the end of a row (row_step) is stepped over.
            points[..., axis] = np.ndarray(
                (height, width),
                dtype=dtype,
                buffer=data,
                offset=offset,
                strides=(row_step, point_step),
            )
    points = points.reshape(-1, 3)
    # One pass over all values answers the common dense case; only a cloud with holes pays for
    # the per-point mask (an axis-1 reduction over 3 columns is ~10x slower than this).
    if not np.isfinite(points).all():
        finite = np.isfinite(points[:, 0]) & np.isfinite(points[:, 1]) & np.isfinite(points[:, 2])
        # np.compress copies whole rows, 2-4x faster than points[finite] here.
        points = np.compress(finite, points, axis=0)
        if points.shape[0] == 0:
            raise InputError(
                f"{where}", f"{width} x {height} points", "no point has finite x, y and z"
            )
    return points


def decode_depth_image(msg: Any, *, where: str = "Image") -> tuple[np.ndarray, str]:
    """The pixels of a REP-118 depth ``sensor_msgs/Image``, as stored.

    Parameters
    ----------
    msg : object
        With the message's fields ``height``, ``width``, ``encoding``, ``is_bigendian``,
        ``step`` and ``data``.
    where : str
        Names the message in errors, e.g. ``"run.bag: /depth[0]"``.

    Returns
    -------
    depth : ndarray, shape (height, width)
        float32 metres for ``32FC1`` (NaN / inf kept as written), uint16 millimetres for
        ``16UC1`` (0 = no valid depth); native byte order, C-contiguous, a new array.
    encoding : str
        ``"32FC1"`` or ``"16UC1"``.

    Raises
    ------
    InputError
        Another encoding (named), an empty image, ``step < width * itemsize``, ``data``
        shorter than ``step * height``.
    """
    encoding = str(getattr(msg, "encoding", ""))
    if encoding not in DEPTH_ENCODINGS:
        raise InputError(
            f"{where}.encoding",
            encoding,
            "is not a depth encoding; depth images must be 32FC1 (metres) or 16UC1 (millimetres)",
        )
    height = _dimension(msg, "height", where)
    width = _dimension(msg, "width", where)
    step = _dimension(msg, "step", where)
    order = ">" if getattr(msg, "is_bigendian", False) else "<"
    dtype = np.dtype(order + DEPTH_ENCODINGS[encoding])
    if height * width == 0:
        raise InputError(f"{where}", f"{width} x {height}", "the depth image is empty")
    if step < width * dtype.itemsize:
        raise InputError(
            f"{where}.step", step, f"must be >= width * {dtype.itemsize} = {width * dtype.itemsize}"
        )
    data = _buffer(getattr(msg, "data", b""), f"{where}.data")
    if data.size < step * height:
        raise InputError(
            f"{where}.data", f"{data.size} bytes", f"shorter than step * height = {step} * {height}"
        )
    stored = np.ndarray(
        (height, width), dtype=dtype, buffer=data, offset=0, strides=(step, dtype.itemsize)
    )
    return stored.astype(dtype.newbyteorder("="), order="C", copy=True), encoding
