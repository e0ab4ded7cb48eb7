"""Playing the robot for the tests of ``afford live``, on loopback only.

A test module calls :func:`confine_to_loopback` before anything opens DDS (Cyclone DDS reads
``CYCLONEDDS_URI`` when a domain starts): no multicast, no interface but 127.0.0.1, so nothing
leaves the machine. Each module takes its own domain id (:func:`domain_for`), and each test its
own topics, so that two runs of the suite side by side do not hear each other.

:class:`Robot` is the robot: a publisher of one sensor topic, and a subscriber of the node's
answers; :func:`start_node` runs ``afford live`` as its own process, as on a robot.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

REAL = Path(__file__).resolve().parents[1] / "data" / "real"


def confine_to_loopback() -> None:
    """Cyclone DDS on 127.0.0.1 only, for this process and the nodes it starts."""
    from afford.live.names import loopback_config

    os.environ["CYCLONEDDS_URI"] = loopback_config()
    os.environ.pop("ROS_DOMAIN_ID", None)


def domain_for(base: int) -> int:
    """A module's domain id: ``base`` plus this run's offset (0..29)."""
    return base + os.getpid() % 30


def unique(name: str) -> str:
    """A topic of this run only: ``/t<pid>_<counter>/<name>``."""
    unique.counter = getattr(unique, "counter", 0) + 1
    return f"/t{os.getpid()}_{unique.counter}/{name}"


def start_node(
    model: str | Path, topic: str, domain: int, *args: str, sigint_ignored: bool = False
) -> subprocess.Popen:
    """``afford live MODEL --topic TOPIC --domain-id DOMAIN --prefix TOPIC's ns ARGS`` as its
    own process (stdout and stderr piped); ``sigint_ignored``: started with SIGINT ignored, as
    a non-interactive shell starts a job in the background (``afford live ... &``)."""
    prefix = topic.rsplit("/", 1)[0] + "/afford"
    argv = [sys.executable, "-m", "afford", "live", str(model), "--topic", topic]
    argv += ["--domain-id", str(domain), "--prefix", prefix, *args]

    def ignore_sigint() -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    return subprocess.Popen(
        argv,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=ignore_sigint if sigint_ignored else None,
    )


def finish(node: subprocess.Popen, timeout_s: float = 30.0) -> tuple[int, str, str]:
    """Wait for the node to exit: (exit status, stdout, stderr)."""
    try:
        out, err = node.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        node.kill()
        out, err = node.communicate()
        raise AssertionError(f"afford live did not exit; its log:\n{err}") from None
    return node.returncode, out, err


class Robot:
    """One sensor topic's publisher and the listener of the node's answers.

    Parameters
    ----------
    domain : int
    topic : str
        The sensor topic; the answers are read under its namespace (``start_node``'s prefix).
    cls : type
        The sensor topic's message class (:mod:`afford.live.messages`).
    """

    def __init__(self, domain: int, topic: str, cls: type) -> None:
        from afford.live import messages
        from afford.live.node import Participant

        self.participant = Participant(domain)
        self.topic = topic
        self.writer = self.participant.writer(topic, cls, sensor=True)
        prefix = topic.rsplit("/", 1)[0] + "/afford"
        self.answers_reader = self.participant.reader(f"{prefix}/affordances", messages.String)
        self.markers_reader = self.participant.reader(f"{prefix}/markers", messages.MarkerArray)
        self.extra: dict[str, Any] = {}

    def also(self, topic: str, cls: type) -> Any:
        """A second writer (a depth camera's camera_info)."""
        self.extra[topic] = self.participant.writer(topic, cls, sensor=True)
        return self.extra[topic]

    def wait_for_node(self, timeout_s: float = 60.0) -> None:
        """Until the node's reader matched this publisher (it has started and subscribed)."""
        from afford.live.node import wait_for_match

        assert wait_for_match(self.writer, timeout_s), "afford live never subscribed"
        assert wait_for_match(self.answers_reader, timeout_s), "afford live never answered"

    def answer(
        self, message: Any, timeout_s: float = 20.0, before: list | None = None
    ) -> dict[str, Any]:
        """Publish ``message`` and return the node's answer to it (its JSON), resending it
        while none came (a best-effort sample may be lost). ``before``: (writer, message)
        pairs written first each time (a camera's CameraInfo)."""
        from afford.live.samples import stamp_ns_of

        stamp = stamp_ns_of(message)
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            for writer, first in before or ():
                writer.write(first)
                time.sleep(0.05)
            self.writer.write(message)
            sent = time.monotonic()
            while time.monotonic() < sent + 2.0:
                for sample in self.answers_reader.take(N=16):
                    if hasattr(sample, "data"):
                        line = json.loads(sample.data)
                        if line["stamp_ns"] == stamp:
                            return line
                time.sleep(0.01)
        raise AssertionError(f"no answer to the message of stamp {stamp}")

    def markers(self) -> list[Any]:
        """The MarkerArrays received so far."""
        return [m for m in self.markers_reader.take(N=64) if hasattr(m, "markers")]

    def close(self) -> None:
        self.participant.close()


def as_live(ts: Any, msg: Any, msgtype: str) -> Any:
    """A ``rosbags`` message as :mod:`afford.live.messages`' class of ``msgtype``, through its
    CDR bytes (as a ROS 2 node would put it on the wire)."""
    from afford.live.messages import ROS_TYPES

    return ROS_TYPES[msgtype].deserialize(bytes(ts.serialize_cdr(msg, msgtype)))


def bag_raw(bag: Path, topic: str) -> list[bytes]:
    """The CDR bytes of every message of a ROS 2 bag's topic, as the recorder stored them."""
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [bytes(raw) for _, _, raw in reader.messages(connections=connections)]
