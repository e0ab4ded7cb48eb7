"""ROS 1 and ROS 2 bags: point clouds and depth images, message by message, without ROS.

Read through the pure-Python ``rosbags`` package (``pip install 'afford[sensors]'``), imported
only when a bag is opened, so ``afford.io`` imports without it. One reader,
``rosbags.highlevel.AnyReader``, opens:

- a ROS 1 bag (a file whose name ends in ``.bag``; message definitions are stored in the bag,
  ROS 1 Noetic's types are the fallback),
- a ROS 2 bag folder (``metadata.yaml`` with sqlite3 ``.db3`` or MCAP ``.mcap`` storage), or a
  bare ``.db3`` / ``.mcap`` storage file (ROS 2 Humble's types are the fallback where the bag
  stores no definitions; ``PointCloud2`` and ``Image`` are the same in every ROS 2 release).

Messages stream one at a time from the storage (the bag is never loaded whole); each becomes a
:class:`SensorMessage` with its points (:func:`afford.io.pointcloud2.decode_pointcloud2`) or
depth pixels (:func:`afford.io.pointcloud2.decode_depth_image`). :func:`camera_intrinsics`
reads a depth camera's ``fx, fy, cx, cy`` from the ``camera_info`` topic beside its images.

Every failure is one :class:`~afford.errors.InputError`: a missing file, a file that is not a
bag, a corrupt or truncated bag (at opening or part way through), a topic that is not there
(the sensor topics present are listed), a message that does not decode. Fields are ``bag`` (the
file; renamed by ``field=``), ``topic`` (the topic asked for), or ``"<file>: <topic>[<k>]..."``
for message ``k`` of a topic.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np

from afford.errors import InputError, shorten
from afford.io.pointcloud2 import DEPTH_ENCODINGS, decode_depth_image, decode_pointcloud2

__all__ = [
    "POINTCLOUD2",
    "IMAGE",
    "BagTopic",
    "SensorMessage",
    "list_topics",
    "sensor_topics",
    "count_messages",
    "iter_sensor_messages",
    "sensor_message",
    "CameraIntrinsics",
    "camera_intrinsics",
]

#: The message types read (``rosbags`` spells ROS 1's ``sensor_msgs/PointCloud2`` this way too).
POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
_KINDS = {POINTCLOUD2: "points", IMAGE: "depth"}
#: The first bytes of a ROS 1 bag.
_ROS1_MAGIC = b"#ROSBAG V2.0"
#: Topics named in one error message at most (a bag may have hundreds).
_MAX_LISTED = 12


class BagTopic(NamedTuple):
    """One topic of a bag: its name, message type and number of messages."""

    topic: str
    msgtype: str
    count: int


class CameraIntrinsics(NamedTuple):
    """A pinhole camera's intrinsics, from the ``K`` matrix of a ``sensor_msgs/CameraInfo``.

    ``fx``, ``fy``, ``cx``, ``cy`` in pixels; ``width`` and ``height`` of the images they are
    for; ``topic`` the CameraInfo topic read.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    topic: str


@dataclasses.dataclass(frozen=True, kw_only=True, eq=False)
class SensorMessage:
    """One point cloud or depth image read from a bag.

    Attributes
    ----------
    stamp_ns : int
        Nanoseconds since the epoch: the message's ``header.stamp`` (when the sensor measured),
        or the bag's log time (when the recorder received it) if the header stamp is zero;
        ``stamp_source`` says which.
    stamp_source : {"header", "log"}
    topic : str
    frame_id : str
        ``header.frame_id``: the frame the points or pixels are in (a depth image's is the
        camera's optical frame, z forward).
    msgtype : str
        ``"sensor_msgs/msg/PointCloud2"`` or ``"sensor_msgs/msg/Image"``.
    kind : {"points", "depth"}
    points : ndarray, shape (N, 3), float64, or None
        Metres in ``frame_id``, finite points only, row-major order (None for a depth image).
    depth : ndarray, shape (height, width), or None
        As stored: float32 metres (``32FC1``) or uint16 millimetres, 0 = invalid (``16UC1``);
        None for a point cloud.
    encoding : {"32FC1", "16UC1"} or None
        The depth image's encoding (None for a point cloud).
    width, height : int
        The message's: pixels of a depth image, the cloud's layout (``height > 1``: organised;
        ``width * height`` points before the non-finite ones were dropped).

    The arrays are read-only (the message is frozen); copy one to change it.
    """

    stamp_ns: int
    stamp_source: Literal["header", "log"]
    topic: str
    frame_id: str
    msgtype: str
    kind: Literal["points", "depth"]
    points: np.ndarray | None
    depth: np.ndarray | None
    encoding: str | None
    width: int
    height: int


def _rosbags(path: Path, field: str) -> tuple[Any, Any]:
    """``AnyReader`` and the fallback typestore for ``path``, importing ``rosbags`` now."""
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise InputError(
            field, str(path), "reading ROS bags needs rosbags: pip install 'afford[sensors]'"
        ) from None
    store = Stores.ROS1_NOETIC if path.suffix == ".bag" else Stores.ROS2_HUMBLE
    return AnyReader, get_typestore(store)


def _unreadable(path: Path, field: str, error: BaseException) -> InputError:
    lines = str(error).strip().splitlines()
    # The path is the error's value already: inside the detail, files are named relative to it.
    detail = (lines[0] if lines else type(error).__name__).replace(f"{path}{os.sep}", "")
    detail = shorten(detail.replace(str(path), path.name), 120)
    if type(error).__name__ != "AnyReaderError":
        detail = f"{type(error).__name__}: {detail}"
    return InputError(field, str(path), f"is not a readable ROS bag, or is corrupt ({detail})")


@contextmanager
def _open(path: str | Path, field: str) -> Iterator[tuple[Any, Path]]:
    """An open ``AnyReader`` on ``path``; every failure of opening is one InputError."""
    path = Path(path)
    if not path.exists():
        raise InputError(field, str(path), "does not exist")
    if path.is_file() and path.suffix != ".bag":
        with suppress(OSError), path.open("rb") as handle:
            if handle.read(len(_ROS1_MAGIC)) == _ROS1_MAGIC:
                # AnyReader tells ROS 1 from ROS 2 by the name alone.
                raise InputError(field, str(path), "is a ROS 1 bag: its name must end in .bag")
    any_reader, typestore = _rosbags(path, field)
    try:
        reader = any_reader([path], default_typestore=typestore)
        reader.open()
    except Exception as error:
        raise _unreadable(path, field, error) from None
    try:
        yield reader, path
    finally:
        with suppress(Exception):
            reader.close()


def _topics(reader: Any) -> list[BagTopic]:
    return [
        BagTopic(name, info.msgtype or "(several types)", int(info.msgcount))
        for name, info in sorted(reader.topics.items())
    ]


def _listing(topics: list[BagTopic]) -> str:
    shown = [
        f"{t.topic} ({t.msgtype}, {t.count} message{'' if t.count == 1 else 's'})"
        for t in topics[:_MAX_LISTED]
    ]
    if len(topics) > _MAX_LISTED:
        shown.append(f"and {len(topics) - _MAX_LISTED} more")
    return ", ".join(shown) if shown else "none"


def _first_encoding(reader: Any, path: Path, field: str, topic: str) -> str | None:
    """The encoding of the first message on an Image topic (None if it has none)."""
    connections = reader.topics[topic].connections
    messages = reader.messages(connections=connections)
    try:
        connection, _, raw = next(messages)
        return str(reader.deserialize(raw, connection.msgtype).encoding)
    except StopIteration:
        return None
    except Exception as error:
        raise _unreadable(path, field, error) from None
    finally:
        messages.close()


def _sensor_topics(reader: Any, path: Path, field: str) -> list[BagTopic]:
    """Topics with messages that are point clouds, or images whose first one is depth."""
    found = []
    for topic in _topics(reader):
        kind = _KINDS.get(topic.msgtype)
        if kind is None or topic.count == 0:
            continue
        if kind == "depth" and _first_encoding(reader, path, field, topic.topic) not in (
            DEPTH_ENCODINGS
        ):
            continue
        found.append(topic)
    return found


def _select(reader: Any, path: Path, field: str, topic: str | None) -> BagTopic:
    """The topic to read: the one named, or the bag's only sensor topic."""
    if topic is not None:
        present = {t.topic: t for t in _topics(reader)}
        if topic not in present:
            raise InputError(
                "topic",
                topic,
                f"is not in {path}; its sensor topics: "
                f"{_listing(_sensor_topics(reader, path, field))}",
            )
        chosen = present[topic]
        if chosen.msgtype not in _KINDS:
            raise InputError(
                "topic", topic, f"carries {chosen.msgtype}, not {POINTCLOUD2} or {IMAGE}"
            )
        return chosen
    candidates = _sensor_topics(reader, path, field)
    if not candidates:
        raise InputError(
            field,
            str(path),
            "has no PointCloud2 topic or depth Image (32FC1 / 16UC1) topic with messages; "
            f"its topics: {_listing(_topics(reader))}",
        )
    if len(candidates) > 1:
        raise InputError(
            "topic",
            None,
            f"not given, and {path} has several sensor topics; name one of: {_listing(candidates)}",
        )
    return candidates[0]


def list_topics(path: str | Path, *, field: str = "bag") -> list[BagTopic]:
    """Every topic of a bag, sorted by name.

    Parameters
    ----------
    path : path-like
        A ROS 1 ``.bag`` file, a ROS 2 bag folder, or a ``.db3`` / ``.mcap`` file.
    field : str
        The name of the input in error messages (the CLI argument).

    Returns
    -------
    list of BagTopic
        ``(topic, msgtype, count)``; counts are the bag's index's (nothing is read).

    Raises
    ------
    InputError
        Missing path, not a bag, corrupt or truncated, ``rosbags`` not installed.
    """
    with _open(path, field) as (reader, _):
        return _topics(reader)


def sensor_topics(path: str | Path, *, field: str = "bag") -> list[BagTopic]:
    """The topics :func:`iter_sensor_messages` can read: point clouds and depth images.

    A ``sensor_msgs/Image`` topic counts when its first message is ``32FC1`` or ``16UC1`` (that
    one message is read); topics without messages are left out.

    Raises
    ------
    InputError
        As :func:`list_topics`.
    """
    with _open(path, field) as (reader, opened):
        return _sensor_topics(reader, opened, field)


def count_messages(path: str | Path, topic: str | None = None, *, field: str = "bag") -> int:
    """How many messages :func:`iter_sensor_messages` with the same ``topic`` yields.

    From the bag's index (no message is read, except the first of each Image topic when
    ``topic`` is None, to tell depth images from colour ones). For a progress bar.

    Raises
    ------
    InputError
        As :func:`iter_sensor_messages` before its first message.
    """
    with _open(path, field) as (reader, opened):
        return _select(reader, opened, field, topic).count


def iter_sensor_messages(
    path: str | Path, *, topic: str | None = None, field: str = "bag"
) -> Iterator[SensorMessage]:
    """The point clouds or depth images of one topic of a bag, one message at a time.

    Parameters
    ----------
    path : path-like
        A ROS 1 ``.bag`` file, a ROS 2 bag folder (sqlite3 or MCAP storage), or a bare
        ``.db3`` / ``.mcap`` file.
    topic : str, optional
        A ``sensor_msgs/PointCloud2`` or ``sensor_msgs/Image`` topic; by default the bag's only
        topic of point clouds or depth images (see :func:`sensor_topics`).
    field : str
        The name of the input in error messages (the CLI argument).

    Yields
    ------
    SensorMessage
        In the bag's log-time order; each is decoded as it is read (the bag stays open until
        the iterator is exhausted or closed).

    Raises
    ------
    InputError
        At the call (the topic is checked before this returns): missing path, not a bag,
        corrupt, ``rosbags`` missing; a ``topic`` not in the bag (the sensor topics present are
        listed) or not of a sensor type; no ``topic`` and none or several sensor topics.
        While iterating: the bag is truncated or corrupt part way (the file is named), or a
        message does not decode (``"<file>: <topic>[<k>]..."``: a cloud without float x, y, z,
        an Image that is not depth, ...).
    """
    with _open(path, field) as (reader, opened):
        chosen = _select(reader, opened, field, topic)
    return _stream(Path(path), chosen, field)


def camera_intrinsics(
    path: str | Path, topic: str, *, field: str = "bag"
) -> CameraIntrinsics | None:
    """The intrinsics of the camera of an image topic, from its sibling ``camera_info`` topic.

    ROS drivers publish a ``sensor_msgs/CameraInfo`` beside each image topic
    (``/camera/depth/image_rect_raw`` -> ``/camera/depth/camera_info``); its first message's
    ``K`` gives ``fx = K[0]``, ``fy = K[4]``, ``cx = K[2]``, ``cy = K[5]``.

    Returns
    -------
    CameraIntrinsics or None
        None when the bag has no CameraInfo message on that sibling topic (the caller then
        needs intrinsics from elsewhere).

    Raises
    ------
    InputError
        As :func:`list_topics`; a CameraInfo whose ``fx`` or ``fy`` is not a positive finite
        number (an uncalibrated camera publishes zeros), or whose ``cx``, ``cy`` are not finite.
    """
    info_topic = f"{topic.rsplit('/', 1)[0]}/camera_info"
    with _open(path, field) as (reader, opened):
        info = reader.topics.get(info_topic)
        if info is None or info.msgtype != CAMERA_INFO or not info.msgcount:
            return None
        messages = reader.messages(connections=info.connections)
        try:
            connection, _, raw = next(messages)
            msg = reader.deserialize(raw, connection.msgtype)
        except StopIteration:
            return None
        except Exception as error:
            raise _unreadable(opened, field, error) from None
        finally:
            messages.close()
    # ROS 2 spells the matrix ``k``, ROS 1 ``K``.
    k = np.asarray(msg.k if hasattr(msg, "k") else msg.K, dtype=np.float64).reshape(-1)
    if k.size != 9:
        raise InputError(f"{opened}: {info_topic}[0].K", k.size, "must hold 9 numbers")
    fx, fy, cx, cy = (float(k[i]) for i in (0, 4, 2, 5))
    if not (np.isfinite([fx, fy, cx, cy]).all() and fx > 0 and fy > 0):
        raise InputError(
            f"{opened}: {info_topic}[0].K",
            [fx, fy, cx, cy],
            "fx, fy must be > 0 and cx, cy finite (an uncalibrated camera publishes zeros)",
        )
    return CameraIntrinsics(fx, fy, cx, cy, int(msg.width), int(msg.height), info_topic)


def _stream(path: Path, chosen: BagTopic, field: str) -> Iterator[SensorMessage]:
    with _open(path, field) as (reader, _):
        connections = reader.topics[chosen.topic].connections
        messages = reader.messages(connections=connections)
        index = 0
        while True:
            try:
                connection, log_ns, raw = next(messages)
                msg = reader.deserialize(raw, connection.msgtype)
            except StopIteration:
                return
            except Exception as error:
                raise _unreadable(path, field, error) from None
            yield sensor_message(
                msg,
                connection.msgtype,
                chosen.topic,
                int(log_ns),
                f"{path}: {chosen.topic}[{index}]",
            )
            index += 1


def sensor_message(msg: Any, msgtype: str, topic: str, log_ns: int, where: str) -> SensorMessage:
    """One deserialised PointCloud2 or Image message as a :class:`SensorMessage`.

    The decoding of :func:`iter_sensor_messages`, for any object with the message's fields (a
    bag's, or one received live: :mod:`afford.live`).

    Parameters
    ----------
    msg : object
        The message (``header``, and PointCloud2's or Image's fields).
    msgtype : str
        ``"sensor_msgs/msg/PointCloud2"`` or ``"sensor_msgs/msg/Image"``.
    topic : str
    log_ns : int
        When it was logged or received (ns): its stamp where ``header.stamp`` is zero.
    where : str
        Names the message in errors (``"run.bag: /points[3]"``).

    Raises
    ------
    InputError
        As :func:`afford.io.pointcloud2.decode_pointcloud2` and ``decode_depth_image``.
    """
    header = msg.header
    stamp_ns = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
    points = depth = encoding = None
    if msgtype == POINTCLOUD2:
        points = decode_pointcloud2(msg, where=where)
        points.setflags(write=False)
    else:
        depth, encoding = decode_depth_image(msg, where=where)
        depth.setflags(write=False)
    return SensorMessage(
        stamp_ns=stamp_ns if stamp_ns else log_ns,
        stamp_source="header" if stamp_ns else "log",
        topic=topic,
        frame_id=str(header.frame_id),
        msgtype=msgtype,
        kind=_KINDS[msgtype],
        points=points,
        depth=depth,
        encoding=encoding,
        width=int(msg.width),
        height=int(msg.height),
    )
