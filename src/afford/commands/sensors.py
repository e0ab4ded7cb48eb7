"""``afford predict`` (a range image, a cloud, a depth image or a bag) and ``afford convert``:
the commands, their flags and their text.

The commands are defined here and added to the CLI by :func:`register`. What INPUT is, how it
is read and projected, and the bag's stream are :mod:`afford.commands.sensor_io`'s; reading is
:mod:`afford.io`'s.

``--sensor-pose x,y,z,roll,pitch,yaw`` is the sensor's pose on the robot (metres, radians, the
robot frame of :mod:`afford.sim.robot`: body centre on the floor, x forward, y left, z up; for a
depth camera the pose of its body frame, x forward, not of its optical frame). Without it the
sensor sits at the model's scanner origin, looking forward.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from afford.commands.options import JsonOption
from afford.commands.sensor_io import (
    KINDS,
    check_png_folder,
    check_range_input,
    check_returns,
    input_kind,
    json_line,
    predict_bag,
    prediction_rows,
    project_file,
    project_message,
    projection_details,
    refuse_flags,
    save_picture,
    scanner_and_robot,
    write_lines,
)
from afford.errors import InputError

__all__ = [
    "TopicOption",
    "SensorPoseOption",
    "IntrinsicsOption",
    "FovOption",
    "LinesOption",
    "parse_numbers",
    "parse_sensor_pose",
    "parse_intrinsics",
    "parse_fov",
    "predict_any",
    "convert_command",
    "render_predictions",
    "render_convert",
    "register",
]

TopicOption = Annotated[
    str | None,
    typer.Option(help="A bag's topic (PointCloud2 or depth Image); default: its only one."),
]
SensorPoseOption = Annotated[
    str | None,
    typer.Option(help="x,y,z,roll,pitch,yaw of the sensor on the robot (m, rad; REP-103)."),
]
IntrinsicsOption = Annotated[
    str | None, typer.Option(help="fx,fy,cx,cy of a depth image (pixels).")
]
FovOption = Annotated[
    str | None,
    typer.Option(help="A cloud's field of view az0,az1,el0,el1 (deg); default: the points' own."),
]
LinesOption = Annotated[
    str | None, typer.Option(help="Also write the predictions as JSON lines (one a message).")
]
INPUT_HELP = "Range image, cloud (.npy .npz .ply .pcd), depth image (.npy .png) or bag."


# -- flags --------------------------------------------------------------------------------------


def parse_numbers(text: str | None, names: tuple[str, ...], *, flag: str) -> list[float] | None:
    """``"1,2,3"`` as finite floats, exactly ``len(names)`` of them (None stays None)."""
    if text is None:
        return None
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != len(names) or not all(math.isfinite(v) for v in values):
        raise InputError(flag, text, f"must be {len(names)} finite numbers: {','.join(names)}")
    return values


def parse_sensor_pose(text: str | None, robot: dict[str, Any] | None = None, scanner: Any = None):
    """The :class:`~afford.sensors.frames.SensorPose` (relative to the model's sensor) of
    ``--sensor-pose`` given on the robot, or None.

    ``robot``: the model's robot (``scanner_forward_m``, ``scanner_height_m``); the paper's
    KURT3D if None. ``scanner``: the model's sensor; a lidar's or a camera's mount
    (``pose_m_deg``, in the same base frame) is the frame the pose is made relative to.
    """
    from afford.sensors.frames import SensorPose
    from afford.sim.robot import RobotSpec

    values = parse_numbers(text, ("x", "y", "z", "roll", "pitch", "yaw"), flag="--sensor-pose")
    if values is None:
        return None
    if scanner is not None and hasattr(scanner, "pose_m_deg"):
        from afford.sensors import mount_rotation

        given = SensorPose(
            x_m=values[0],
            y_m=values[1],
            z_m=values[2],
            roll_rad=values[3],
            pitch_rad=values[4],
            yaw_rad=values[5],
        )
        model_rot = mount_rotation(scanner)
        rotation = model_rot.T @ given.rotation
        shift = model_rot.T @ (given.translation_m - np.asarray(scanner.pose_m_deg[:3]))
        roll, pitch, yaw = _rpy_of(rotation)
        return SensorPose(
            x_m=float(shift[0]),
            y_m=float(shift[1]),
            z_m=float(shift[2]),
            roll_rad=roll,
            pitch_rad=pitch,
            yaw_rad=yaw,
        )
    default = RobotSpec()
    robot = robot or {}
    forward = float(robot.get("scanner_forward_m", default.scanner_forward_m))
    height = float(robot.get("scanner_height_m", default.scanner_height_m))
    x, y, z, roll, pitch, yaw = values
    return SensorPose(
        x_m=x - forward, y_m=y, z_m=z - height, roll_rad=roll, pitch_rad=pitch, yaw_rad=yaw
    )


def _rpy_of(rotation: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad) with ``Rz(yaw) Ry(pitch) Rx(roll) = rotation``."""
    pitch = math.asin(max(-1.0, min(1.0, -float(rotation[2, 0]))))
    roll = math.atan2(float(rotation[2, 1]), float(rotation[2, 2]))
    yaw = math.atan2(float(rotation[1, 0]), float(rotation[0, 0]))
    return roll, pitch, yaw


def parse_intrinsics(text: str | None):
    """The :class:`~afford.sensors.depth.Intrinsics` of ``--intrinsics fx,fy,cx,cy``, or None."""
    from afford.commands.flags import named_as_flags
    from afford.sensors.depth import Intrinsics

    values = parse_numbers(text, ("fx", "fy", "cx", "cy"), flag="--intrinsics")
    if values is None:
        return None
    fields = {"fx_px": "--intrinsics fx", "fy_px": "--intrinsics fy"}
    with named_as_flags(fields):
        return Intrinsics(fx_px=values[0], fy_px=values[1], cx_px=values[2], cy_px=values[3])


def parse_fov(text: str | None):
    """The :class:`~afford.sensors.frames.FieldOfView` of ``--fov az0,az1,el0,el1``, or None."""
    from afford.commands.flags import named_as_flags
    from afford.sensors.frames import FieldOfView

    values = parse_numbers(text, ("az0", "az1", "el0", "el1"), flag="--fov")
    if values is None:
        return None
    with named_as_flags({"azimuth_deg": "--fov", "elevation_deg": "--fov"}):
        return FieldOfView(azimuth_deg=tuple(values[:2]), elevation_deg=tuple(values[2:]))


# -- predict ------------------------------------------------------------------------------------


def predict_any(
    model_path: str | os.PathLike,
    input_path: str | os.PathLike,
    *,
    png: str | os.PathLike | None = None,
    out: str | os.PathLike | None = None,
    overwrite: bool = False,
    topic: str | None = None,
    sensor_pose: str | None = None,
    intrinsics: str | None = None,
    fov: str | None = None,
    progress: Callable[[int, int, str], None] | None = None,
    write_line: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Afforded / not / unknown per behaviour for any INPUT (see the module).

    Parameters
    ----------
    png : path, optional
        A picture file; for a bag a folder of one picture a message (``NNNNNN_<stamp>.png``).
    out : path, optional
        JSON lines: one per message (a bag), or one (any other input).
    sensor_pose, intrinsics, fov, topic : str, optional
        The flags as typed.
    write_line : callable, optional
        Where a bag's lines go as they come when there is no ``out`` (the CLI: stdout).

    Returns
    -------
    dict (JSON-ready)
        A range image: :func:`afford.commands.learning.predict_command`'s result and ``out``.
        A cloud or depth image: ``model``, ``input``, ``kind``, ``format``, ``behaviours``
        (``afforded`` and ``margin`` None where unknown), ``n_features_computed``, the
        projection's coverage and counts, ``field_of_view``, ``png``, ``out``. A bag:
        :func:`afford.commands.sensor_io.predict_bag`'s summary and ``model``.
    """
    from afford.commands.outputs import check_outputs
    from afford.io.models import read_model

    flags = {"--sensor-pose": sensor_pose, "--intrinsics": intrinsics, "--fov": fov}
    parsed_k, parsed_fov = parse_intrinsics(intrinsics), parse_fov(fov)
    parse_sensor_pose(sensor_pose)  # malformed: refused before anything is read
    kind = input_kind(input_path, intrinsics=parsed_k)
    refuse_flags(kind, {**flags, "--topic": topic})
    # A bag's --png is a folder of pictures, checked as one; both outputs are checked together
    # so that they cannot clash (--out x.jsonl --png x.jsonl).
    folders = {"--png": lambda path: check_png_folder(path, overwrite)} if kind == "bag" else {}
    outputs = check_outputs({"--out": out, "--png": png}, overwrite=overwrite, folders=folders)
    folder = outputs.get("--png") if kind == "bag" else None
    if kind == "range":
        from afford.commands.learning import predict_command

        result = predict_command(model_path, input_path, png=png, overwrite=overwrite)
        if out is not None:
            write_lines(
                out,
                [
                    json_line(
                        result["behaviours"], None, input=str(input_path), stamp_ns=None, topic=None
                    )
                ],
            )
        return {**result, "out": None if out is None else str(out)}
    saved = read_model(model_path)
    scanner, robot = scanner_and_robot(saved)
    pose = parse_sensor_pose(sensor_pose, robot, scanner)
    if kind == "bag":
        summary = predict_bag(
            saved,
            Path(input_path),
            topic=topic,
            pose=pose,
            intrinsics=parsed_k,
            fov=parsed_fov,
            out=out,
            png=folder,
            progress=progress,
            write_line=write_line,
        )
        return {"model": str(model_path), **summary}
    projected, details = project_file(
        Path(input_path), kind, scanner=scanner, pose=pose, intrinsics=parsed_k, fov=parsed_fov
    )
    rows, _ = prediction_rows(saved, projected)
    if out is not None:
        write_lines(
            out,
            [json_line(rows, projected.coverage, input=str(input_path), stamp_ns=None, topic=None)],
        )
    if png is not None:
        save_picture(Path(png), projected, rows, scanner)
    return {
        "model": str(model_path),
        "input": str(input_path),
        "kind": {"cloud": "cloud", "depth": "depth image"}[kind],
        **details,
        "behaviours": rows,
        "n_features_computed": int(saved.model.union_features_.size),
        **projection_details(projected),
        "png": None if png is None else str(png),
        "out": None if out is None else str(out),
    }


# -- convert ------------------------------------------------------------------------------------


def _sensor_for(sensor: str | None, model: str | os.PathLike | None) -> tuple[Any, Any]:
    """The sensor (and the model's robot) ``convert`` writes the image of: the model's, or
    ``--sensor``'s, or the paper's scanner; a model and a different ``--sensor`` are refused."""
    from afford.geometry import ScannerSpec
    from afford.sensors import read_sensor

    chosen = None if sensor is None else read_sensor(sensor)
    if model is None:
        return chosen or ScannerSpec(), None
    from afford.io.models import read_model

    scanner, robot = scanner_and_robot(read_model(model))
    if chosen is not None and chosen != scanner:
        raise InputError(
            "--sensor", sensor, f"is not the sensor the model {Path(model).name} was learned with"
        )
    return scanner, robot


def convert_command(
    input_path: str | os.PathLike,
    out: str | os.PathLike,
    *,
    overwrite: bool = False,
    topic: str | None = None,
    sensor_pose: str | None = None,
    intrinsics: str | None = None,
    fov: str | None = None,
    sensor: str | None = None,
    model: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """Write INPUT's range image (float32 metres) to ``out`` (``.npy``).

    In the image of ``model``'s sensor, or of ``sensor`` (a preset or a sensor JSON file), or
    else of the paper's scanner (360 x 360); of a bag, its first message on the topic. Given
    both, the model's sensor must be ``sensor``.

    Returns
    -------
    dict (JSON-ready)
        ``input``, ``kind``, ``out``, and (not a range image) the projection's coverage and
        counts, a bag's ``topic`` and ``stamp_ns``.
    """
    from afford.commands.flags import named_as_flags
    from afford.commands.outputs import check_outputs
    from afford.io.range_images import load_range_image, save_range_image

    flags = {"--sensor-pose": sensor_pose, "--intrinsics": intrinsics, "--fov": fov}
    parsed_k, parsed_fov = parse_intrinsics(intrinsics), parse_fov(fov)
    scanner, robot = _sensor_for(sensor, model)
    pose = parse_sensor_pose(sensor_pose, robot, scanner)
    kind = input_kind(input_path, intrinsics=parsed_k, scanner=scanner)
    refuse_flags(kind, {**flags, "--topic": topic})
    check_outputs({"--out": out}, overwrite=overwrite)
    result: dict[str, Any] = {"input": str(input_path), "kind": KINDS[kind], "out": str(out)}
    if kind == "range":
        image = load_range_image(input_path, scanner, field="INPUT").image
        check_range_input(image, scanner, str(input_path))  # as predict refuses it
        save_range_image(out, image, overwrite=overwrite)
        return {**result, "coverage_fraction": 1.0}
    if kind == "bag":
        from afford.io.bags import iter_sensor_messages

        with named_as_flags({"topic": "--topic"}):
            messages = iter_sensor_messages(input_path, topic=topic, field="INPUT")
            message = next(iter(messages), None)
        if message is None:
            raise InputError("INPUT", str(input_path), "holds no message on its sensor topic")
        projected, _ = project_message(
            Path(input_path),
            message,
            scanner=scanner,
            pose=pose,
            intrinsics=parsed_k,
            fov=parsed_fov,
        )
        # The one image convert writes: none with no return (predict marks such a message of
        # a stream unknown; a conversion of it would only look like one).
        where = f"{input_path}: {message.topic} at stamp {message.stamp_ns}"
        check_returns(projected, where)
        details = {"topic": message.topic, "stamp_ns": message.stamp_ns}
    else:
        projected, details = project_file(
            Path(input_path), kind, scanner=scanner, pose=pose, intrinsics=parsed_k, fov=parsed_fov
        )
    save_range_image(out, projected.image, overwrite=overwrite)
    return {**result, **details, **projection_details(projected)}


# -- the commands -------------------------------------------------------------------------------


def _stdout_line(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford predict`` and ``afford convert`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command()
    def predict(
        model: Annotated[str, typer.Argument(metavar="MODEL", help="A model file.")],
        range_path: Annotated[str, typer.Argument(metavar="INPUT", help=INPUT_HELP)],
        png: Annotated[
            str | None, typer.Option(help="Picture (a bag: a folder of one a message).")
        ] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
        as_json: JsonOption = False,
        topic: TopicOption = None,
        sensor_pose: SensorPoseOption = None,
        intrinsics: IntrinsicsOption = None,
        fov: FovOption = None,
        out: LinesOption = None,
    ) -> None:
        """Predict per behaviour: afforded, not, or unknown where the sensor saw too little."""
        bar, update = progress_bar("predict")
        with bar:
            result = predict_any(
                model,
                range_path,
                png=png,
                out=out,
                overwrite=overwrite,
                topic=topic,
                sensor_pose=sensor_pose,
                intrinsics=intrinsics,
                fov=fov,
                progress=update,
                write_line=_stdout_line,
            )
        if not result.get("streamed"):
            emit(result, as_json, lambda r: print(render_predictions(r)))

    @app.command()
    def convert(
        input_path: Annotated[str, typer.Argument(metavar="INPUT", help=INPUT_HELP)],
        out: Annotated[str, typer.Option(help="Range image to write (.npy, float32 metres).")],
        overwrite: Annotated[bool, typer.Option(help="Replace an existing --out.")] = False,
        topic: TopicOption = None,
        sensor_pose: SensorPoseOption = None,
        intrinsics: IntrinsicsOption = None,
        fov: FovOption = None,
        sensor: Annotated[
            str | None, typer.Option(help="The image's sensor: a preset or a JSON file.")
        ] = None,
        model: Annotated[
            str | None, typer.Option(help="Take the sensor (and robot) from this model file.")
        ] = None,
        as_json: JsonOption = False,
    ) -> None:
        """Write a sensor's data as the model's range image (docs/io.md)."""
        result = convert_command(
            input_path,
            out,
            overwrite=overwrite,
            topic=topic,
            sensor_pose=sensor_pose,
            intrinsics=intrinsics,
            fov=fov,
            sensor=sensor,
            model=model,
        )
        emit(result, as_json, lambda r: print(render_convert(r)))


# -- text ---------------------------------------------------------------------------------------


def _verdict(afforded: bool | None) -> str:
    return "unknown" if afforded is None else ("afforded" if afforded else "not afforded")


def render_predictions(result: dict[str, Any]) -> str:
    """``afford predict``'s result for people (a file's predictions, or a bag's summary)."""
    if "n_messages" in result:
        lines = [
            f"{result['input']} {result['topic']}: {result['n_messages']} messages, "
            f"{result['n_all_known']} with every behaviour known, "
            f"{result['messages_per_s']} messages/s"
        ]
        for row in result["behaviours"]:
            rate = row["afforded_rate"]
            shown = "-" if rate is None else f"{rate:.3f}"
            lines.append(f"{row['name']:<16}known {row['known_rate']:.3f}   afforded {shown}")
    else:
        coverage = result.get("coverage_fraction", 1.0)
        lines = [
            f"{result.get('input', result.get('image'))} ({result['n_features_computed']} "
            f"features computed, {100 * coverage:.1f} % of the image covered)"
        ]
        for row in result["behaviours"]:
            margin = "" if row["margin"] is None else f"   margin {row['margin']:+.3f}"
            lines.append(f"{row['name']:<16}{_verdict(row['afforded']):>14}{margin}")
    for key, label in (("png", "picture"), ("out", "predictions")):
        if result.get(key):
            lines.append(f"{label}: {result[key]}")
    return "\n".join(lines)


def render_convert(result: dict[str, Any]) -> str:
    """``afford convert``'s result for people."""
    coverage = result.get("coverage_fraction", 1.0)
    return (
        f"{result['out']}: range image of {result['input']} ({result['kind']}), "
        f"{100 * coverage:.1f} % covered"
    )
