"""ROS 2's names on DDS, the domain id, and a loopback-only configuration: plain Python, no
Cyclone DDS needed.

ROS 2 (``rmw_cyclonedds``, ``rmw_fastrtps``) maps a topic ``/points`` to the DDS topic
``rt/points`` and a message type ``sensor_msgs/msg/PointCloud2`` to the DDS type
``sensor_msgs::msg::dds_::PointCloud2_``; the domain id is ``ROS_DOMAIN_ID`` (0 if unset), at
most 232 (the highest whose RTPS ports fit in 16 bits with the standard port mapping).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping

from afford.errors import InputError

__all__ = [
    "MAX_DOMAIN_ID",
    "dds_topic",
    "ros_topic",
    "sibling_topic",
    "dds_type",
    "ros_type",
    "domain_id",
    "loopback_config",
]

#: The highest DDS domain id (RTPS port mapping: 7400 + 250 * id + offsets < 65536).
MAX_DOMAIN_ID = 232
#: One token of a ROS 2 name: a letter or ``_`` first, then letters, digits, ``_``.
_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def dds_topic(topic: str, *, field: str = "--topic") -> str:
    """The DDS topic of a ROS 2 topic: ``/points`` -> ``rt/points`` (a relative name is taken
    in the root namespace, as a node without a namespace takes it).

    Raises
    ------
    InputError
        ``field``: not a valid ROS 2 topic name (empty, ``//``, a trailing ``/``, a token not
        starting with a letter or ``_``, characters other than letters, digits, ``_``, ``/``).
    """
    text = str(topic)
    tokens = text.removeprefix("/").split("/")
    if not text or not all(_TOKEN.fullmatch(token) for token in tokens):
        raise InputError(
            field,
            text,
            "is not a ROS 2 topic name (tokens of letters, digits and _, not starting with a "
            "digit, joined by /)",
        )
    return "rt/" + "/".join(tokens)


def ros_topic(dds_name: str) -> str | None:
    """The ROS 2 topic of a DDS topic (``rt/points`` -> ``/points``), or None if it is not one
    (ROS 2's services and actions use ``rq/`` and ``rr/``)."""
    return "/" + dds_name[3:] if dds_name.startswith("rt/") else None


def sibling_topic(topic: str, name: str) -> str:
    """The topic ``name`` beside ``topic``: ``/camera/depth/image_rect_raw`` and
    ``camera_info`` give ``/camera/depth/camera_info`` (as ROS drivers name them)."""
    parent = "/" + topic.strip("/").rpartition("/")[0]
    return parent.rstrip("/") + "/" + name


def dds_type(ros_name: str) -> str:
    """``sensor_msgs/msg/PointCloud2`` -> ``sensor_msgs::msg::dds_::PointCloud2_``."""
    package, kind, name = ros_name.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def ros_type(dds_name: str) -> str:
    """``sensor_msgs::msg::dds_::PointCloud2_`` -> ``sensor_msgs/msg/PointCloud2`` (any other
    DDS type name is returned as it is)."""
    parts = dds_name.split("::")
    if len(parts) == 4 and parts[2] == "dds_" and parts[3].endswith("_"):
        return f"{parts[0]}/{parts[1]}/{parts[3][:-1]}"
    return dds_name


def domain_id(flag: int | None, env: Mapping[str, str] | None = None) -> int:
    """The domain to join: ``--domain-id``, else ``ROS_DOMAIN_ID``, else 0.

    Raises
    ------
    InputError
        ``--domain-id`` (or ``ROS_DOMAIN_ID``, where the value came from there) not an
        integer 0 .. 232.
    """
    env = os.environ if env is None else env
    field, value = "--domain-id", flag
    if flag is None:
        text = env.get("ROS_DOMAIN_ID", "").strip()
        if not text:
            return 0
        field = "ROS_DOMAIN_ID"
        try:
            value = int(text)
        except ValueError:
            raise InputError(field, text, f"must be an integer 0..{MAX_DOMAIN_ID}") from None
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_DOMAIN_ID:
        raise InputError(field, value, f"must be an integer 0..{MAX_DOMAIN_ID}")
    return value


def loopback_config(*, receive_buffer: str = "8MB") -> str:
    """A Cyclone DDS configuration (``CYCLONEDDS_URI``'s text) that speaks only on 127.0.0.1.

    No multicast and no other interface: discovery by unicast to the local participants. For
    tests, benchmarks and a publisher on the same machine; a robot's network needs its own.
    ``receive_buffer``: the socket receive buffer asked for (the kernel's ``rmem_max`` caps
    it): a 120,000-point cloud is ~2 MB, a burst the default ~200 kB buffer drops part of.
    """
    return (
        '<CycloneDDS><Domain id="any"><General><Interfaces>'
        '<NetworkInterface address="127.0.0.1"/></Interfaces>'
        "<AllowMulticast>false</AllowMulticast></General>"
        f'<Internal><SocketReceiveBufferSize min="default" max="{receive_buffer}"/></Internal>'
        "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
        '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
    )
