"""ROS 2 messages built from arrays and back: what ``afford live`` publishes (its markers) and
what a test or a benchmark publishes playing the robot (a cloud, a depth image, a camera's
intrinsics).

Built as a ROS 2 driver writes them: a cloud as ``float32`` x, y, z (and intensity) fields,
little-endian, one row; a depth image as REP-118 ``32FC1`` metres or ``16UC1`` millimetres;
``CameraInfo`` with ``K`` (and ``P``) from ``fx, fy, cx, cy``. Reading is
:func:`afford.io.pointcloud2.decode_pointcloud2` and its depth decoder, on these messages as
on a bag's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from afford.live import messages as msgs

__all__ = [
    "ARROW",
    "COLOURS",
    "header",
    "stamp_ns_of",
    "pointcloud2",
    "depth_image",
    "camera_info",
    "behaviour_markers",
]

#: ``visualization_msgs/msg/Marker`` ARROW and ADD.
ARROW, ADD = 0, 0
#: An arrow's colour (r, g, b, a) by verdict: afforded green, not afforded red, unknown grey.
COLOURS: dict[bool | None, tuple[float, float, float, float]] = {
    True: (0.1, 0.8, 0.1, 1.0),
    False: (0.9, 0.1, 0.1, 1.0),
    None: (0.6, 0.6, 0.6, 1.0),
}


def header(stamp_ns: int, frame_id: str) -> msgs.Header:
    """A ``std_msgs/msg/Header`` of a stamp in nanoseconds since the epoch."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return msgs.Header(stamp=msgs.Time(sec=sec, nanosec=nanosec), frame_id=str(frame_id))


def stamp_ns_of(message: object) -> int:
    """A message's ``header.stamp`` in nanoseconds since the epoch."""
    stamp = message.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def pointcloud2(
    points: np.ndarray,
    *,
    stamp_ns: int,
    frame_id: str,
    intensity: np.ndarray | None = None,
) -> msgs.PointCloud2:
    """A one-row cloud of float32 ``x, y, z`` (+ ``intensity``), 12 or 16 bytes a point."""
    xyz = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    columns = [xyz] if intensity is None else [xyz, np.asarray(intensity, np.float32)[:, None]]
    block = np.ascontiguousarray(np.concatenate(columns, axis=1), dtype="<f4")
    names = ("x", "y", "z", "intensity")[: block.shape[1]]
    fields = [
        msgs.PointField(name=name, offset=4 * i, datatype=7, count=1)
        for i, name in enumerate(names)
    ]
    return msgs.PointCloud2(
        header=header(stamp_ns, frame_id),
        height=1,
        width=block.shape[0],
        fields=fields,
        is_bigendian=False,
        point_step=block.itemsize * block.shape[1],
        row_step=block.itemsize * block.size,
        data=block.tobytes(),
        is_dense=bool(np.isfinite(xyz).all()),
    )


def depth_image(depth: np.ndarray, *, stamp_ns: int, frame_id: str) -> msgs.Image:
    """A depth image: float32 metres as ``32FC1``, uint16 millimetres as ``16UC1``."""
    array = np.asarray(depth)
    dtype = "<u2" if array.dtype == np.uint16 else "<f4"
    encoding = "16UC1" if dtype == "<u2" else "32FC1"
    block = np.ascontiguousarray(array, dtype=dtype)
    return msgs.Image(
        header=header(stamp_ns, frame_id),
        height=block.shape[0],
        width=block.shape[1],
        encoding=encoding,
        is_bigendian=0,
        step=block.shape[1] * block.itemsize,
        data=block.tobytes(),
    )


def camera_info(
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    *,
    width: int,
    height: int,
    stamp_ns: int,
    frame_id: str,
) -> msgs.CameraInfo:
    """A rectified pinhole camera's ``CameraInfo`` (no distortion)."""
    k = [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0]
    p = [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msgs.CameraInfo(
        header=header(stamp_ns, frame_id),
        height=int(height),
        width=int(width),
        distortion_model="plumb_bob",
        d=[0.0] * 5,
        k=[float(v) for v in k],
        r=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p=[float(v) for v in p],
    )


def behaviour_markers(
    verdicts: Sequence[bool | None],
    arrows: np.ndarray,
    *,
    stamp_ns: int,
    frame_id: str,
    namespace: str = "afford",
    lifetime_s: float = 1.0,
) -> msgs.MarkerArray:
    """One ARROW marker a behaviour (id = its index) from ``arrows[i]`` (start, end), coloured
    by its verdict (:data:`COLOURS`).

    ``lifetime_s``: a viewer drops an arrow this long after it came, so that arrows do not
    outlive a node that stopped answering (a new answer replaces them, id by id, before).
    """
    sec, nanosec = divmod(int(round(lifetime_s * 1e9)), 1_000_000_000)
    markers = []
    for i, (verdict, (start, end)) in enumerate(zip(verdicts, arrows, strict=True)):
        r, g, b, a = COLOURS[verdict]
        markers.append(
            msgs.Marker(
                header=header(stamp_ns, frame_id),
                ns=namespace,
                id=i,
                type=ARROW,
                action=ADD,
                # With two points an arrow's scale is shaft diameter, head diameter, head length.
                scale=msgs.Vector3(x=0.04, y=0.09, z=0.12),
                color=msgs.ColorRGBA(r=r, g=g, b=b, a=a),
                lifetime=msgs.Duration(sec=sec, nanosec=nanosec),
                points=[msgs.Point(x=float(x), y=float(y), z=float(z)) for x, y, z in (start, end)],
            )
        )
    return msgs.MarkerArray(markers=markers)
