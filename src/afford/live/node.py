"""A ROS 2 node on Cyclone DDS, without ROS: it subscribes to a sensor topic and publishes
answers; and the small publisher and subscriber that play a robot in tests and benchmarks.

:class:`LiveNode` joins a domain, learns the type of a topic's publishers from DDS discovery
(the ``DCPSPublication`` built-in topic, as ``ros2 topic info`` does), subscribes to it with
ROS 2's sensor-data QoS (best effort, keep last 1: a frame that arrives while the last is being
answered replaces it, none queues) and publishes on ``<prefix>/affordances``
(``std_msgs/msg/String``) and ``<prefix>/markers`` (``visualization_msgs/msg/MarkerArray``),
reliable, keep last 10 (ROS 2's default QoS, which RViz and ``ros2 topic echo`` read). A depth
``Image`` topic brings its sibling ``camera_info`` (the latest one is kept).

Cyclone DDS reads ``CYCLONEDDS_URI`` itself: the interfaces, discovery peers, buffer sizes of
the user's configuration apply. Every failure to start is one :class:`~afford.errors.InputError`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from afford.errors import InputError, shorten
from afford.live.names import dds_topic, ros_topic, ros_type, sibling_topic

__all__ = [
    "POINTCLOUD2",
    "IMAGE",
    "CAMERA_INFO",
    "SENSOR_TYPES",
    "require_cyclonedds",
    "Received",
    "BadSample",
    "take_one",
    "wait_for_match",
    "Participant",
    "LiveNode",
]

POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
#: The sensor types read, in the order they are named in messages.
SENSOR_TYPES = (POINTCLOUD2, IMAGE)


def require_cyclonedds(field: str = "afford live") -> None:
    """Import Cyclone DDS now, or refuse in one line saying what to install.

    Raises
    ------
    InputError
        ``field``: ``cyclonedds`` is not installed (or its C library does not load).
    """
    try:
        import cyclonedds.domain  # noqa: F401
    except ImportError as error:
        raise InputError(
            field,
            shorten(str(error), 80),
            "needs Cyclone DDS: pip install 'afford[live]'",
        ) from None


def _message_types() -> Any:
    from afford.live import messages

    return messages


def _qos(kind: str) -> Any:
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration

    if kind == "sensor":
        # ROS 2's sensor-data QoS, keep last 1: a slow frame is replaced, never queued.
        return Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1))
    # ROS 2's default QoS (rclcpp's and rclpy's): what RViz and ros2 topic echo ask for.
    return Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.History.KeepLast(10),
        Policy.Durability.Volatile,
    )


@dataclass(frozen=True)
class Received:
    """One sample taken from a topic.

    Attributes
    ----------
    message : object
        The message (:mod:`afford.live.messages`).
    taken_s : float
        ``time.perf_counter()`` when it was taken from the reader (before it was decoded): the
        start of the node's latency.
    source_ns : int
        The writer's source timestamp (ns since the epoch): when it was sent.
    """

    message: Any
    taken_s: float
    source_ns: int


class BadSample(Exception):
    """A sample that arrived but could not be decoded (its bytes are not the type's)."""


class Participant:
    """A domain participant with readers and writers of ROS 2 topics by their ROS names.

    Parameters
    ----------
    domain : int
        The domain id (checked by :func:`afford.live.names.domain_id`).

    Raises
    ------
    InputError
        Cyclone DDS missing, or refusing to start (a bad ``CYCLONEDDS_URI``: it is named).
    """

    def __init__(self, domain: int) -> None:
        import os

        require_cyclonedds()
        from cyclonedds.core import DDSException
        from cyclonedds.domain import DomainParticipant

        try:
            self.participant = DomainParticipant(domain)
        except DDSException as error:
            uri = os.environ.get("CYCLONEDDS_URI")
            field, value = ("CYCLONEDDS_URI", shorten(uri, 80)) if uri else ("--domain-id", domain)
            raise InputError(
                field, value, f"Cyclone DDS could not join domain {domain} ({error})"
            ) from None
        self.domain = domain
        self._topics: dict[str, Any] = {}

    def _topic(self, topic: str, cls: type) -> Any:
        from cyclonedds.topic import Topic

        name = dds_topic(topic)
        if name not in self._topics:
            self._topics[name] = Topic(self.participant, name, cls)
        return self._topics[name]

    def writer(self, topic: str, cls: type, *, sensor: bool = False) -> Any:
        """A ``DataWriter`` of ``cls`` on the ROS 2 ``topic`` (sensor QoS if ``sensor``)."""
        from cyclonedds.pub import DataWriter

        qos = _qos("sensor" if sensor else "default")
        return DataWriter(self.participant, self._topic(topic, cls), qos=qos)

    def reader(self, topic: str, cls: type, *, sensor: bool = False) -> Any:
        """A ``DataReader`` of ``cls`` on the ROS 2 ``topic`` (sensor QoS if ``sensor``)."""
        from cyclonedds.sub import DataReader

        qos = _qos("sensor" if sensor else "default")
        return DataReader(self.participant, self._topic(topic, cls), qos=qos)

    def close(self) -> None:
        """Leave the domain (the participant's readers and writers go with it)."""
        participant, self.participant = getattr(self, "participant", None), None
        self._topics = {}
        if participant is not None:
            # Cyclone's Python binding deletes an entity (and its readers and writers) in
            # __del__; called now, the other participants learn at once that this one left.
            participant.__del__()

    def __enter__(self) -> Participant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def take_one(reader: Any, waitset: Any, timeout_s: float) -> Received | None:
    """The newest valid sample of ``reader`` within ``timeout_s``, or None.

    Raises
    ------
    BadSample
        A sample whose bytes do not decode as the reader's type (it is gone from the reader).
    """
    from cyclonedds.util import duration

    if waitset.wait(duration(microseconds=max(1, int(timeout_s * 1e6)))) == 0:
        return None
    taken = time.perf_counter()
    try:
        samples = reader.take(N=1)
    except Exception as error:  # noqa: BLE001 - Cyclone's decoder raises any kind
        raise BadSample(f"{type(error).__name__}: {shorten(str(error), 100)}") from None
    for sample in samples:
        info = getattr(sample, "sample_info", None)
        if info is not None and info.valid_data and hasattr(sample, "header"):
            return Received(sample, taken, int(info.source_timestamp))
    return None


def wait_for_match(endpoint: Any, timeout_s: float) -> bool:
    """Whether a writer (a reader) matched a reader (a writer) of its topic within
    ``timeout_s``: a best-effort sample written before is lost, so a publisher that must not
    lose its first waits for this."""
    matched = getattr(endpoint, "get_matched_subscriptions", None)
    if matched is None:  # a reader
        matched = endpoint.get_matched_publications
    end = time.monotonic() + timeout_s
    while not matched():
        if time.monotonic() > end:
            return False
        time.sleep(0.01)
    return True


def _waitset(participant: Any, reader: Any) -> Any:
    from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet

    waitset = WaitSet(participant)
    waitset.attach(ReadCondition(reader, SampleState.NotRead | ViewState.Any | InstanceState.Any))
    return waitset


class LiveNode(Participant):
    """``afford live``'s node: one sensor topic in, the answers out (see the module).

    Parameters
    ----------
    domain : int
    topic : str
        The sensor's ROS 2 topic (``/points``).
    prefix : str
        The answers' namespace: ``<prefix>/affordances`` and ``<prefix>/markers``.
    """

    def __init__(self, domain: int, topic: str, *, prefix: str = "/afford") -> None:
        dds_topic(topic)  # a bad name is refused before the domain is joined
        for name in ("affordances", "markers"):
            dds_topic(f"{prefix.rstrip('/')}/{name}", field="--prefix")
        super().__init__(domain)
        from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication

        messages = _message_types()
        self.topic = topic if topic.startswith("/") else "/" + topic
        self.answers_topic = f"{prefix.rstrip('/')}/affordances"
        self.markers_topic = f"{prefix.rstrip('/')}/markers"
        # Writers first, so that RViz and ros2 topic list see the answers' topics at once.
        self._answers = self.writer(self.answers_topic, messages.String)
        self._markers = self.writer(self.markers_topic, messages.MarkerArray)
        self._discovery = BuiltinDataReader(self.participant, BuiltinTopicDcpsPublication)
        self._writers: dict[Any, tuple[str, str]] = {}
        self._guid = self.participant.get_guid()
        self.sensor_type: str | None = None
        self._reader = self._waitset = self._info_reader = None
        self._camera_info: Any = None

    def publishers(self) -> dict[str, set[str]]:
        """ROS 2 topic -> the ROS types its publishers (other than this node's) write, from
        discovery so far (publishers that left are dropped)."""
        for sample in self._discovery.take(N=256):
            key = getattr(sample, "key", None)
            name = getattr(sample, "topic_name", None)
            if name is None:
                self._writers.pop(key, None)  # a writer that is gone
            elif getattr(sample, "participant_key", None) != self._guid:
                topic = ros_topic(name)
                if topic is not None:
                    self._writers[key] = (topic, ros_type(sample.type_name))
        found: dict[str, set[str]] = {}
        for topic, kind in self._writers.values():
            found.setdefault(topic, set()).add(kind)
        return found

    def subscribe(self, sensor_type: str) -> None:
        """Read the sensor topic as ``sensor_type`` (a depth Image: its camera_info too)."""
        messages = _message_types()
        cls = messages.PointCloud2 if sensor_type == POINTCLOUD2 else messages.Image
        self._reader = self.reader(self.topic, cls, sensor=True)
        self._waitset = _waitset(self.participant, self._reader)
        self.sensor_type = sensor_type
        if sensor_type == IMAGE:
            info = sibling_topic(self.topic, "camera_info")
            # Best effort reads a reliable publisher too (drivers use either).
            self._info_reader = self.reader(info, messages.CameraInfo, sensor=True)

    @property
    def camera_info_topic(self) -> str:
        return sibling_topic(self.topic, "camera_info")

    def take(self, timeout_s: float) -> Received | None:
        """The newest sensor message within ``timeout_s`` (None if none came).

        Raises
        ------
        BadSample
            One arrived whose bytes do not decode.
        """
        return take_one(self._reader, self._waitset, timeout_s)

    def camera_info(self) -> Any:
        """The latest CameraInfo on the depth topic's sibling ``camera_info``, or None."""
        if self._info_reader is not None:
            for sample in self._info_reader.take(N=16):
                info = getattr(sample, "sample_info", None)
                if info is not None and info.valid_data and hasattr(sample, "k"):
                    self._camera_info = sample
        return self._camera_info

    def publish(self, text: str, markers: Any) -> None:
        """Write one answer: the JSON ``text`` and the ``markers`` (a MarkerArray)."""
        messages = _message_types()
        self._answers.write(messages.String(data=text))
        self._markers.write(markers)
