"""Test data: ROS messages in chosen byte layouts, and bags written with ``rosbags``' writers.

For any test that needs a bag (the readers' tests, the commands' tests). Pytest puts a test
file's own folder on ``sys.path`` (the tests are not packages), so a test in ``tests/io`` imports
it as ``_bag_writers``; one elsewhere puts ``tests/io`` on the path first::

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))  # outside tests/io
    from _bag_writers import write_cloud_bag

    bag = write_cloud_bag(tmp_path / "run", [points_a, points_b], storage="mcap")

``storage`` is ``"sqlite3"`` or ``"mcap"`` (a ROS 2 bag folder, version 9) or ``"ros1"`` (a ROS 1
``.bag`` file; ``.bag`` is appended to the path if missing). Messages are built with the
typestore of the storage (:func:`typestore_for`): ROS 1 Noetic's Header has ``seq``, ROS 2's
has not.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

STORAGES = ("sqlite3", "mcap", "ros1")
POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
#: PointField datatypes by NumPy kind.
DATATYPES = {"i1": 1, "u1": 2, "i2": 3, "u2": 4, "i4": 5, "u4": 6, "f4": 7, "f8": 8}


def typestore_for(storage: str) -> Any:
    """The ``rosbags`` typestore whose messages a bag of ``storage`` holds."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC if storage == "ros1" else Stores.ROS2_HUMBLE)


def header(ts: Any, stamp_ns: int, frame_id: str) -> Any:
    """A ``std_msgs/Header`` of ``ts`` (with ``seq`` where the store's Header has it)."""
    time = ts.types["builtin_interfaces/msg/Time"](
        sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000
    )
    fields = [name for name, _ in ts.fielddefs["std_msgs/msg/Header"][1]]
    extra = {"seq": 0} if "seq" in fields else {}
    return ts.types["std_msgs/msg/Header"](**extra, stamp=time, frame_id=frame_id)


def pointcloud2(
    ts: Any,
    points: np.ndarray,
    *,
    height: int = 1,
    xyz: str = "f4",
    big_endian: bool = False,
    names: Sequence[str] = ("x", "y", "z"),
    offsets: Sequence[int] | None = None,
    extra: Sequence[tuple[str, str, int]] | None = None,
    point_step: int | None = None,
    row_padding: int = 0,
    stamp_ns: int = 1_700_000_000_123_456_789,
    frame_id: str = "lidar",
) -> Any:
    """A ``sensor_msgs/PointCloud2`` holding ``points`` in the layout asked for.

    Parameters
    ----------
    points : ndarray, shape (height * width, 3)
        Written row-major into ``height`` rows (NaN rows are written as NaN).
    xyz : str
        NumPy kind of the three coordinates (``"f4"``, ``"f8"``, or an integer kind to make a
        bad cloud).
    names : three str
        The coordinates' field names (change one to make a cloud without ``z``).
    offsets : three int, optional
        Byte offsets of x, y, z inside a point (consecutive from 0 by default).
    extra : (name, kind, offset) triples, optional
        More fields (intensity, ring, ...), filled with 0.5 / 7; by default a float32
        ``intensity`` right after z.
    point_step : int, optional
        Bytes per point (the end of the last field by default); more leaves padding.
    row_padding : int
        Bytes appended to each row (``row_step = width * point_step + row_padding``).
    """
    points = np.asarray(points)
    width = points.shape[0] // height
    order = ">" if big_endian else "<"
    size = np.dtype(xyz).itemsize
    offsets = list(offsets) if offsets is not None else [0, size, 2 * size]
    extra = (("intensity", "f4", 3 * size),) if extra is None else extra
    layout = [(n, xyz, o) for n, o in zip(names, offsets, strict=True)] + list(extra)
    end = max(o + np.dtype(k).itemsize for _, k, o in layout)
    point_step = point_step or end
    dtype = np.dtype(
        {
            "names": [n for n, _, _ in layout],
            "formats": [order + k for _, k, _ in layout],
            "offsets": [o for _, _, o in layout],
            "itemsize": point_step,
        }
    )
    row_step = width * point_step + row_padding
    data = np.zeros(row_step * height, dtype=np.uint8)
    rows = np.ndarray(
        (height, width), dtype=dtype, buffer=data, offset=0, strides=(row_step, point_step)
    )
    grid = points.reshape(height, width, 3)
    for axis, name in enumerate(names):
        with np.errstate(invalid="ignore"):
            rows[name] = grid[..., axis]
    for name, kind, _ in extra:
        rows[name] = 0.5 if kind.startswith("f") else 7
    point_field = ts.types["sensor_msgs/msg/PointField"]
    fields = [point_field(name=n, offset=o, datatype=DATATYPES[k], count=1) for n, k, o in layout]
    return ts.types[POINTCLOUD2](
        header=header(ts, stamp_ns, frame_id),
        height=height,
        width=width,
        fields=fields,
        is_bigendian=big_endian,
        point_step=point_step,
        row_step=row_step,
        data=data,
        is_dense=bool(np.isfinite(points).all()),
    )


def depth_image(
    ts: Any,
    depth: np.ndarray,
    *,
    encoding: str = "16UC1",
    big_endian: bool = False,
    row_padding: int = 0,
    stamp_ns: int = 1_700_000_000_000_000_000,
    frame_id: str = "camera_depth_optical_frame",
) -> Any:
    """A ``sensor_msgs/Image`` holding ``depth`` (float32 for 32FC1, uint16 for 16UC1).

    ``row_padding`` bytes end each row (``step = width * itemsize + row_padding``); any other
    ``encoding`` (``"rgb8"``) is written with the array's bytes as they are.
    """
    depth = np.asarray(depth)
    height, width = depth.shape[:2]
    order = ">" if big_endian else "<"
    row = depth.reshape(height, -1).astype(depth.dtype.newbyteorder(order)).view(np.uint8)
    padded = np.zeros((height, row.shape[1] + row_padding), dtype=np.uint8)
    padded[:, : row.shape[1]] = row
    return ts.types[IMAGE](
        header=header(ts, stamp_ns, frame_id),
        height=height,
        width=width,
        encoding=encoding,
        is_bigendian=big_endian,
        step=padded.shape[1],
        data=padded.reshape(-1),
    )


def camera_info(
    ts: Any,
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    *,
    width: int,
    height: int,
    stamp_ns: int = 1_700_000_000_000_000_000,
    frame_id: str = "camera_depth_optical_frame",
) -> Any:
    """A ``sensor_msgs/CameraInfo`` with ``K = [fx 0 cx; 0 fy cy; 0 0 1]``, no distortion."""
    k = np.array([fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0])
    p = np.array([fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0])
    names = [name for name, _ in ts.fielddefs["sensor_msgs/msg/CameraInfo"][1]]
    upper = "K" in names  # ROS 1 spells the matrices D, K, R, P
    matrices = {"d": np.zeros(5), "k": k, "r": np.eye(3).reshape(-1), "p": p}
    roi = ts.types["sensor_msgs/msg/RegionOfInterest"](
        x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
    )
    return ts.types["sensor_msgs/msg/CameraInfo"](
        header=header(ts, stamp_ns, frame_id),
        height=height,
        width=width,
        distortion_model="plumb_bob",
        **{(key.upper() if upper else key): value for key, value in matrices.items()},
        binning_x=0,
        binning_y=0,
        roi=roi,
    )


def write_bag(
    path: Path,
    storage: str,
    messages: Iterable[tuple[str, str, int, Any]],
    *,
    compression: str | None = None,
) -> Path:
    """Write ``(topic, msgtype, log_time_ns, message)`` tuples to a new bag; return its path.

    Messages must come from :func:`typestore_for` ``(storage)``. A ROS 2 bag is a folder
    (``path``, holding ``<name>.db3`` or ``<name>.mcap``); a ROS 1 bag is the file
    ``path`` with ``.bag`` appended if missing. ``compression``: ``"message"`` or ``"file"``
    (zstd) for a ROS 2 bag, ``"bz2"`` or ``"lz4"`` chunks for a ROS 1 bag.
    """
    ts = typestore_for(storage)
    path = Path(path)
    if storage == "ros1":
        from rosbags.rosbag1 import Writer

        path = path if path.suffix == ".bag" else path.with_name(path.name + ".bag")
        writer = Writer(path)
        if compression:
            writer.set_compression(Writer.CompressionFormat[compression.upper()])
        serialize = ts.serialize_ros1
    else:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

        plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
        writer = Writer(path, version=9, storage_plugin=plugin)
        if compression:
            writer.set_compression(CompressionMode[compression.upper()], CompressionFormat.ZSTD)
        serialize = ts.serialize_cdr
    connections: dict[str, Any] = {}
    with writer:
        for topic, msgtype, log_ns, msg in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            writer.write(connections[topic], log_ns, serialize(msg, msgtype))
    return path


def storage_file(bag: Path) -> Path:
    """The file holding a bag's messages (the .bag, or a ROS 2 folder's .db3 or .mcap)."""
    if bag.is_file():
        return bag
    (found,) = [p for p in bag.iterdir() if p.suffix in (".db3", ".mcap")]
    return found


def write_cloud_bag(
    path: Path,
    clouds: Sequence[np.ndarray],
    *,
    storage: str = "sqlite3",
    topic: str = "/points",
    frame_id: str = "lidar",
    start_ns: int = 1_700_000_000_000_000_000,
    period_ns: int = 100_000_000,
    compression: str | None = None,
) -> Path:
    """A bag of one PointCloud2 topic: cloud k (float32 x, y, z + intensity) stamped (and logged)
    at ``start_ns + k * period_ns``."""
    ts = typestore_for(storage)
    return write_bag(
        path,
        storage,
        (
            (
                topic,
                POINTCLOUD2,
                start_ns + k * period_ns,
                pointcloud2(ts, cloud, stamp_ns=start_ns + k * period_ns, frame_id=frame_id),
            )
            for k, cloud in enumerate(clouds)
        ),
        compression=compression,
    )
