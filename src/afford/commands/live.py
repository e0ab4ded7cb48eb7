"""``afford live MODEL --topic /points``: afford as a ROS 2 node, on Cyclone DDS, without ROS.

It joins the ROS 2 domain (``--domain-id``, else ``ROS_DOMAIN_ID``; ``CYCLONEDDS_URI`` as Cyclone
reads it), learns the topic's type from its publishers, and answers each
``sensor_msgs/msg/PointCloud2`` (or depth ``sensor_msgs/msg/Image`` with its ``camera_info``) on
``<prefix>/affordances`` (``std_msgs/msg/String``: the JSON line ``afford predict`` writes for a
bag's message) and ``<prefix>/markers`` (one arrow a behaviour). Each message goes through
``afford predict``'s own path for a bag's message (:func:`afford.io.bags.sensor_message`,
:func:`afford.commands.sensor_io.project_sensor_message`, ``prediction_rows``, ``json_line``),
so the answers are the same. The transport is :mod:`afford.live`'s; this module is the glue and
the log (docs/live.md).

A bad message before the first answer (the topic carries clouds afford cannot read) is refused
in one line, exit 2; after it, a bad message is logged once per kind of fault and skipped.
``--max-messages N`` exits 0 after N answers; Ctrl-C (or SIGTERM) exits 0 with the summary.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated, Any

import numpy as np
import typer

from afford.commands.sensors import FovOption, SensorPoseOption
from afford.errors import InputError

__all__ = ["live_command", "render_live", "register"]

#: How long one wait for a message lasts: the longest Ctrl-C waits to be seen.
_POLL_S = 0.1


def _percentile(values: list[float], q: float) -> float | None:
    """The ``q``-th percentile of ``values`` (ms, 2 decimals), or None if there are none."""
    return round(float(np.percentile(values, q)), 2) if values else None


def _log_stderr(text: str) -> None:
    """One line of the node's log, on stderr at once (a log read while it runs)."""
    sys.stderr.write(f"afford live: {text}\n")
    sys.stderr.flush()


@contextmanager
def _signals_as_interrupt() -> Iterator[None]:
    """SIGINT (Ctrl-C, ``ros2 launch``) and SIGTERM (systemd, ``kill``) stop the node, in the
    main thread.

    SIGINT is installed here, not left to Python's default: a process started from a
    non-interactive shell's background (``afford live ... &`` in a script, a test runner run
    with ``&``) inherits SIGINT ignored, and Python then installs no handler for it, so the
    node would never see its Ctrl-C. Exploration leaves an ignored SIGINT ignored
    (:func:`afford.data.interrupts.stops_on_every_ctrl_c`): a job's Ctrl-C is the shell's to
    give. A node is different: SIGINT is how it is told to stop (``ros2 launch``, ``kill
    -INT``), wherever it was started.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = {sig: signal.signal(sig, interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _model_mount(scanner: Any, robot: dict | None) -> tuple[np.ndarray, list[float]]:
    """The model sensor's frame in the robot's base frame: rotation and origin."""
    if hasattr(scanner, "pose_m_deg"):
        from afford.sensors import mount_rotation

        return mount_rotation(scanner), list(scanner.pose_m_deg[:3])
    from afford.sim.robot import RobotSpec

    default, robot = RobotSpec(), robot or {}
    forward = float(robot.get("scanner_forward_m", default.scanner_forward_m))
    height = float(robot.get("scanner_height_m", default.scanner_height_m))
    return np.eye(3), [forward, 0.0, height]


def _warm_up(saved: Any, scanner: Any, pose: Any, fov: Any, sensor_type: str) -> None:
    """Project and predict once on made-up data of the topic's kind, so that the first real
    message does not pay for loading the compiled kernels (~0.5 s)."""
    from types import SimpleNamespace

    from afford.commands.sensor_io import prediction_rows, project_sensor_message
    from afford.live.node import IMAGE
    from afford.sensors.depth import Intrinsics

    rng = np.random.default_rng(0)
    directions = rng.normal(size=(20_000, 3))
    points = 3.0 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    made_up = SimpleNamespace(kind="points", points=points, topic="(warm-up)")
    intrinsics = None
    if sensor_type == IMAGE:
        depth = np.full((24, 32), 2.0, np.float32)
        made_up = SimpleNamespace(kind="depth", depth=depth, encoding="32FC1", topic="(warm-up)")
        intrinsics = Intrinsics(fx_px=20.0, fy_px=20.0, cx_px=15.5, cy_px=11.5)
    try:
        projected = project_sensor_message(
            made_up, scanner=scanner, pose=pose, intrinsics=intrinsics, fov=fov
        )
        prediction_rows(saved, projected)
    except InputError:
        pass  # made-up data a sensor cannot take: the first real message then compiles


class _Skips:
    """Bad messages after the first answer: each kind of fault logged once, all counted."""

    def __init__(self, log: Callable[[str], None]) -> None:
        self.log, self.counts = log, {}

    def add(self, topic: str, reason: str) -> None:
        if reason not in self.counts:
            self.log(f"skipping a bad message on {topic} (logged once): {reason}")
        self.counts[reason] = self.counts.get(reason, 0) + 1


def _fault(error: InputError) -> str:
    """An error's text without its message index, so that one fault is one kind."""
    import re

    return re.sub(r"\[\d+\]", "", str(error), count=1)


def _wait_for_type(node: Any, topic: str, log: Callable[[str], None]) -> str:
    """The sensor type the topic's publishers write, once one is discovered."""
    from afford.live.node import SENSOR_TYPES

    announced = False
    while True:
        types = node.publishers().get(topic)
        if types:
            readable = [t for t in SENSOR_TYPES if t in types]
            if readable:
                return readable[0]
            raise InputError(
                "--topic",
                topic,
                f"carries {', '.join(sorted(types))}; afford live reads "
                f"{' or '.join(SENSOR_TYPES)}",
            )
        if not announced:
            log(f"waiting for a publisher on {topic} (domain {node.domain})")
            announced = True
        time.sleep(_POLL_S)


def _intrinsics_of(info: Any) -> Any:
    from afford.sensors.depth import Intrinsics

    fx, fy, cx, cy = (float(info.k[i]) for i in (0, 4, 2, 5))
    if not (all(math.isfinite(v) for v in (fx, fy, cx, cy)) and fx > 0 and fy > 0):
        return None  # an uncalibrated camera publishes zeros: as if it had none
    return Intrinsics(fx_px=fx, fy_px=fy, cx_px=cx, cy_px=cy)


def live_command(
    model_path: str | os.PathLike,
    *,
    topic: str,
    sensor: str | None = None,
    sensor_pose: str | None = None,
    fov: str | None = None,
    intrinsics: str | None = None,
    domain_id: int | None = None,
    prefix: str = "/afford",
    max_messages: int | None = None,
    log: Callable[[str], None] = _log_stderr,
    quiet: bool = False,
) -> dict[str, Any]:
    """Answer every message of a ROS 2 sensor topic until ``max_messages`` or Ctrl-C.

    Parameters
    ----------
    model_path : path
        A model file (or ``general``).
    topic : str
        The sensor's ROS 2 topic: PointCloud2, or a 32FC1 / 16UC1 Image.
    sensor : str, optional
        The sensor (preset or JSON file) the data comes from: refused unless it is the model's.
    sensor_pose, fov, intrinsics : str, optional
        As ``afford predict``'s flags (``intrinsics``: instead of the ``camera_info`` topic).
    domain_id : int, optional
        Default ``ROS_DOMAIN_ID``, else 0.
    prefix : str
        The answers' topics: ``<prefix>/affordances`` and ``<prefix>/markers``.
    max_messages : int, optional
        Stop after this many answers.
    log : callable
        Where the log's lines go (the CLI: stderr); ``quiet``: only the start, faults, the end.

    Returns
    -------
    dict (JSON-ready)
        ``model``, ``topic``, ``type``, ``domain_id``, ``answers_topic``, ``markers_topic``,
        ``n_answered``, ``n_skipped``, ``skipped`` (fault -> count), ``latency_ms`` (receive to
        publish: ``median``, ``p95``, ``max``), ``since_sent_ms`` (the publisher's send to
        publish, same clock: ``median``, ``p95``), ``seconds``, ``stopped``
        (``"max-messages"`` or ``"interrupted"``).

    Raises
    ------
    InputError
        A bad flag, model or domain; Cyclone DDS missing; a topic of another type; a bad
        message before the first answer.
    """
    from afford.commands.sensor_io import scanner_and_robot
    from afford.commands.sensors import parse_fov, parse_intrinsics, parse_sensor_pose
    from afford.io.models import read_model
    from afford.live import names
    from afford.live.node import require_cyclonedds

    if max_messages is not None and max_messages < 1:
        raise InputError("--max-messages", max_messages, "must be at least 1")
    names.dds_topic(topic)
    names.dds_topic(f"{prefix.rstrip('/')}/affordances", field="--prefix")
    domain = names.domain_id(domain_id)
    parsed_k, parsed_fov = parse_intrinsics(intrinsics), parse_fov(fov)
    parse_sensor_pose(sensor_pose)  # malformed: refused before the model is read
    require_cyclonedds()
    saved = read_model(model_path)
    scanner, robot = scanner_and_robot(saved)
    if sensor is not None:
        from afford.sensors import read_sensor

        if read_sensor(sensor) != scanner:
            raise InputError("--sensor", sensor, "is not the sensor the model was learned with")
    pose = parse_sensor_pose(sensor_pose, robot, scanner)
    from afford.live.node import LiveNode

    node = LiveNode(domain, topic, prefix=prefix)
    state = {"n": 0, "latency": [], "sent": [], "skips": _Skips(log), "type": None}
    started = time.perf_counter()
    stopped = "max-messages"
    try:
        with _signals_as_interrupt():
            state["type"] = _wait_for_type(node, node.topic, log)
            _warm_up(saved, scanner, pose, parsed_fov, state["type"])
            node.subscribe(state["type"])
            log(
                f"reading {node.topic} ({state['type']}); answering on {node.answers_topic} "
                f"and {node.markers_topic}"
            )
            _answer(
                node,
                saved,
                scanner=scanner,
                mount=_model_mount(scanner, robot),
                pose=pose,
                fov=parsed_fov,
                intrinsics=parsed_k,
                max_messages=max_messages,
                state=state,
                log=None if quiet else log,
            )
    except KeyboardInterrupt:
        stopped = "interrupted"
    finally:
        node.close()
    latency, sent, skips = state["latency"], state["sent"], state["skips"]
    summary = {
        "model": str(model_path),
        "topic": node.topic,
        "type": state["type"],
        "domain_id": domain,
        "answers_topic": node.answers_topic,
        "markers_topic": node.markers_topic,
        "n_answered": state["n"],
        "n_skipped": sum(skips.counts.values()),
        "skipped": dict(skips.counts),
        "latency_ms": {
            "median": _percentile(latency, 50),
            "p95": _percentile(latency, 95),
            "max": _percentile(latency, 100),
        },
        "since_sent_ms": {"median": _percentile(sent, 50), "p95": _percentile(sent, 95)},
        "seconds": round(time.perf_counter() - started, 3),
        "stopped": stopped,
    }
    log(f"stopped ({stopped}): {render_live(summary)}")
    return summary


def _answer(
    node: Any,
    saved: Any,
    *,
    scanner: Any,
    mount: tuple[np.ndarray, list[float]],
    pose: Any,
    fov: Any,
    intrinsics: Any,
    max_messages: int | None,
    state: dict[str, Any],
    log: Callable[[str], None] | None,
) -> None:
    """The loop: take, decode, project, predict, publish, log; until ``max_messages``
    answers (``state`` collects the counts and latencies; ``log`` None: no line a message)."""
    from afford.commands.sensor_io import json_line, prediction_rows, project_sensor_message
    from afford.io.bags import sensor_message
    from afford.live.node import IMAGE, BadSample
    from afford.live.samples import behaviour_markers
    from afford.sensors.headings import heading_arrows

    rotations = saved.provenance["rotation_deg"]
    arrows = {
        optical: heading_arrows(
            rotations,
            mount_rotation=mount[0],
            mount_translation_m=mount[1],
            pose=pose,
            optical=optical,
        )
        for optical in (False, True)
    }
    index, waiting_for_info = 0, False
    while max_messages is None or state["n"] < max_messages:
        try:
            got = node.take(_POLL_S)
        except BadSample as error:
            if state["n"] == 0:
                raise InputError(f"{node.topic}[{index}]", "its bytes", str(error)) from None
            state["skips"].add(node.topic, str(error))
            index += 1
            continue
        if got is None:
            continue
        k = intrinsics
        if node.sensor_type == IMAGE and k is None:
            info = node.camera_info()
            if info is None and node.camera_info_topic in node.publishers():
                if not waiting_for_info:
                    _say(log, f"waiting for the first message on {node.camera_info_topic}")
                    waiting_for_info = True
                continue  # its CameraInfo is coming: answer as a bag with it would be
            k = None if info is None else _intrinsics_of(info)
        try:
            message = sensor_message(
                got.message, node.sensor_type, node.topic, got.source_ns, f"{node.topic}[{index}]"
            )
            projected = project_sensor_message(
                message, scanner=scanner, pose=pose, intrinsics=k, fov=fov
            )
            rows, _ = prediction_rows(saved, projected)
        except InputError as error:
            if state["n"] == 0:
                raise
            state["skips"].add(node.topic, _fault(error))
            index += 1
            continue
        index += 1
        line = json_line(
            rows,
            projected.coverage,
            stamp_ns=message.stamp_ns,
            topic=message.topic,
            frame_id=message.frame_id,
        )
        verdicts = [row["afforded"] for row in rows]
        markers = behaviour_markers(
            verdicts,
            arrows[message.kind == "depth"],
            stamp_ns=message.stamp_ns,
            frame_id=message.frame_id,
        )
        node.publish(line, markers)
        latency_ms = 1e3 * (time.perf_counter() - got.taken_s)
        state["latency"].append(latency_ms)
        state["sent"].append((time.time_ns() - got.source_ns) / 1e6)
        state["n"] += 1
        known = [v for v in verdicts if v is not None]
        _say(
            log,
            f"{message.topic} {message.stamp_ns}: {sum(known)} afforded, "
            f"{len(known) - sum(known)} not, {len(verdicts) - len(known)} unknown; "
            f"{latency_ms:.1f} ms receive to publish",
        )


def _say(log: Callable[[str], None] | None, text: str) -> None:
    """``log(text)`` unless the log is quiet (None)."""
    if log is not None:
        log(text)


# -- the command --------------------------------------------------------------------------------


def render_live(result: dict[str, Any]) -> str:
    """``afford live``'s summary for people."""
    latency = result["latency_ms"]
    text = (
        f"{result['topic']} ({result['type'] or 'no publisher seen'}): "
        f"{result['n_answered']} answered on "
        f"{result['answers_topic']}, {result['n_skipped']} skipped"
    )
    if latency["median"] is not None:
        text += f"; latency median {latency['median']} ms, p95 {latency['p95']} ms"
    return text


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford live`` to the CLI's ``app`` (``emit``: :mod:`afford.cli`'s printer; the
    progress bar and the console are not used)."""

    @app.command()
    def live(
        model: Annotated[str, typer.Argument(metavar="MODEL", help="A model file.")],
        topic: Annotated[
            str, typer.Option(help="The sensor's ROS 2 topic: PointCloud2 or a depth Image.")
        ],
        sensor: Annotated[
            str | None,
            typer.Option(help="The data's sensor (preset or JSON file): must be the model's."),
        ] = None,
        sensor_pose: SensorPoseOption = None,
        fov: FovOption = None,
        intrinsics: Annotated[
            str | None, typer.Option(help="fx,fy,cx,cy of the depth images (default: camera_info).")
        ] = None,
        domain_id: Annotated[
            int | None, typer.Option(help="The ROS 2 domain (default: ROS_DOMAIN_ID, else 0).")
        ] = None,
        prefix: Annotated[
            str, typer.Option(help="The answers' namespace: PREFIX/affordances, PREFIX/markers.")
        ] = "/afford",
        max_messages: Annotated[
            int | None, typer.Option(help="Stop after this many answers (exit 0).")
        ] = None,
        quiet: Annotated[bool, typer.Option(help="Log no line per message.")] = False,
        as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    ) -> None:
        """Answer a ROS 2 sensor topic live: affordances and markers (docs/live.md)."""
        result = live_command(
            model,
            topic=topic,
            sensor=sensor,
            sensor_pose=sensor_pose,
            fov=fov,
            intrinsics=intrinsics,
            domain_id=domain_id,
            prefix=prefix,
            max_messages=max_messages,
            quiet=quiet,
        )
        emit(result, as_json, lambda r: print(render_live(r)))
