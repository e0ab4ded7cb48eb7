"""The parts of ``afford predict`` / ``afford convert`` on sensor data that are not flags: what
INPUT is, a file or one message of a bag projected, predictions as rows and JSON lines,
pictures, and a bag streamed.

What INPUT is (:func:`input_kind`): a folder or a ``.bag`` / ``.db3`` / ``.mcap`` file is a bag;
``.ply``, ``.pcd``, ``.npz`` a cloud; ``.png`` a depth image; a ``.npy`` is decided by its header:
a structured array or a last axis of 3 is a cloud, a 2-D array a depth image when
``--intrinsics`` is given, else a range image (the old ``afford predict MODEL RANGE``).

Glue only (:mod:`afford.commands.sensors` parses the flags and holds the commands): the
files are :mod:`afford.io`'s, the projection :mod:`afford.sensors.clouds`',
:mod:`afford.sensors.depth`'s and :mod:`afford.sensors.sensor_images`', the prediction the model's
(:meth:`~afford.learning.model.AffordanceModel.predict_image` with the coverage), the picture
:mod:`afford.learning.plot`'s, the bag :mod:`afford.io.bags`'.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from afford.errors import InputError

BAG_SUFFIXES = (".bag", ".db3", ".mcap")
#: What each kind of INPUT is called in messages.
KINDS = {"range": "range image", "cloud": "cloud", "depth": "depth image", "bag": "bag"}

__all__ = [
    "BAG_SUFFIXES",
    "KINDS",
    "input_kind",
    "refuse_flags",
    "project_file",
    "check_returns",
    "check_range_input",
    "scanner_and_robot",
    "project_message",
    "project_sensor_message",
    "prediction_rows",
    "save_picture",
    "json_line",
    "projection_details",
    "write_lines",
    "check_png_folder",
    "predict_bag",
]


def input_kind(path: str | os.PathLike, *, intrinsics: Any = None, scanner: Any = None) -> str:
    """``"bag"``, ``"cloud"``, ``"depth"`` or ``"range"`` for INPUT (see the module).

    Raises
    ------
    InputError
        Missing input, an unknown suffix, a 2-D ``.npy`` that is not a range image without
        ``--intrinsics``.
    """
    from afford.geometry import ScannerSpec
    from afford.io.npy import ZIP_MAGIC, read_npy_header

    path = Path(path)
    suffix = path.suffix.lower()
    if path.is_dir() or suffix in BAG_SUFFIXES:
        return "bag"
    if not path.exists():
        raise InputError("INPUT", str(path), "does not exist")
    if suffix in (".ply", ".pcd", ".npz"):
        return "cloud"
    if suffix == ".png":
        return "depth"
    if suffix != ".npy":
        raise InputError(
            "INPUT",
            str(path),
            "is not a range image, cloud, depth image or bag (.npy, .npz, .ply, .pcd, .png, "
            ".bag, .db3, .mcap or a ROS 2 bag folder)",
        )
    try:
        with path.open("rb") as handle:
            header = None
            if handle.read(len(ZIP_MAGIC)) != ZIP_MAGIC:
                handle.seek(0)
                header = read_npy_header(handle)
    except (OSError, ValueError, EOFError):
        header = None
    scanner = scanner or ScannerSpec()
    # Whatever the range-image loader refuses keeps its old message (field RANGE): an archive,
    # not a .npy, Python objects, a header claiming more than a raw scan.
    if header is None or header.dtype.hasobject:
        return "range"
    shape = header.shape
    if header.dtype.names or (
        len(shape) in (2, 3) and shape[-1] == 3 and shape != scanner.image_shape
    ):
        return "cloud"
    if len(shape) != 2:
        return "range"
    if intrinsics is not None:
        return "depth"
    if shape in (scanner.image_shape, scanner.raw_shape) and header.dtype.kind == "f":
        return "range"
    if math.prod(shape) > math.prod(scanner.raw_shape) or header.dtype.kind not in "uif":
        return "range"
    raise InputError(
        "--intrinsics",
        f"none, for {path.name} ({shape[0]} x {shape[1]} {header.dtype})",
        f"must be given (fx,fy,cx,cy in pixels): not a {scanner.image_shape[0]} x "
        f"{scanner.image_shape[1]} range image, so a depth image",
    )


def refuse_flags(kind: str, flags: dict[str, Any]) -> None:
    allowed = {
        "range": (),
        "cloud": ("--sensor-pose", "--fov"),
        "depth": ("--sensor-pose", "--intrinsics"),
        "bag": ("--sensor-pose", "--intrinsics", "--fov", "--topic"),
    }[kind]
    for flag, value in flags.items():
        if value is not None and flag not in allowed:
            raise InputError(flag, value, f"does not apply to a {KINDS[kind]}")


def _own_image(scanner: Any) -> bool:
    """Whether the model's sensor is a lidar or a camera (data goes into its own image)."""
    from afford.geometry import ScannerSpec

    return not isinstance(scanner, ScannerSpec)


def project_points_for(points, *, scanner, pose, fov):
    """A cloud in the model's image: the KURT3D's sphere, or a lidar's or camera's own."""
    if _own_image(scanner):
        from afford.sensors.sensor_images import sensor_image_from_points

        return sensor_image_from_points(points, scanner, pose=pose, field_of_view=fov)
    from afford.sensors.clouds import range_image_from_points

    return range_image_from_points(points, scanner=scanner, pose=pose, field_of_view=fov)


def project_file(path: Path, kind: str, *, scanner, pose, intrinsics, fov):
    """(ProjectedImage, details) of a cloud or depth file."""
    import numpy as np

    from afford.sensors.depth import range_image_from_depth

    if kind == "cloud":
        from afford.io.clouds import read_cloud

        cloud = read_cloud(path, field="INPUT")
        projected = _named(
            lambda: project_points_for(cloud.points, scanner=scanner, pose=pose, fov=fov),
            path,
        )
        details = {"format": cloud.format, "fields": list(cloud.fields)}
        return check_returns(projected, str(path)), details
    if _own_image(scanner):
        from afford.sensors.sensor_images import sensor_image_from_depth

        depth, fmt = _read_depth(path, np)
        projected = _named(
            lambda: sensor_image_from_depth(depth, scanner, intrinsics, pose=pose), path
        )
        return check_returns(projected, str(path)), {"format": fmt, "shape": list(depth.shape)}
    if intrinsics is None:
        raise InputError(
            "--intrinsics",
            f"none, for {path.name}",
            "must be given for a depth image (fx,fy,cx,cy in pixels)",
        )
    depth, fmt = _read_depth(path, np)
    projected = _named(
        lambda: range_image_from_depth(depth, intrinsics, scanner=scanner, pose=pose), path
    )
    return check_returns(projected, str(path)), {"format": fmt, "shape": list(depth.shape)}


def _read_depth(path: Path, np) -> tuple[Any, str]:
    from afford.io.depth import read_depth_png

    if path.suffix.lower() == ".png":
        return read_depth_png(path, field="INPUT"), "png 16UC1"
    from afford.io.clouds import read_npy_header_checked

    read_npy_header_checked(path, field="INPUT")
    return np.load(path, allow_pickle=False), "npy"


def _named(call: Callable[[], Any], path: Path) -> Any:
    """``call()``, an error about its array named by the file it came from."""
    try:
        return call()
    except InputError as error:
        if error.field.split(" ")[0] in ("points", "depth", "rays"):
            raise InputError(
                f"INPUT {error.field}", f"{path.name}: {error.value}", error.reason
            ) from None
        raise


def check_returns(projected: Any, where: str) -> Any:
    """``projected`` if it holds a return; else INPUT refused, saying where its points went.

    An input with no return anywhere (every point at the origin, behind the sensor, beyond its
    range) has nothing to predict from; written as an image it would be all "no return", a
    conversion that only looks like one. So predict and convert refuse it at the input.
    """
    if projected.n_returns > 0:
        return projected
    far = projected.n_points - projected.n_invalid - projected.n_outside
    raise InputError(
        "INPUT",
        where,
        f"holds no return: of its {projected.n_points} points or readings "
        f"{projected.n_invalid} are at the origin or not finite, {projected.n_outside} outside "
        f"the sensor's field of view, {far} at or beyond its range",
    )


def check_range_input(image: Any, scanner: Any, where: str) -> Any:
    """A range image given as INPUT, refused as the features would refuse it (NaN, infinite or
    negative ranges; no pixel nearer than ``max_range_m``), naming INPUT."""
    max_range = float(scanner.max_range_m)
    if not np.isfinite(image).all():
        reason = "holds NaN or infinite ranges (no return reads max_range_m)"
    elif (image < 0).any():
        reason = "holds negative ranges"
    elif not ((image > 0) & (image < max_range)).any():
        reason = f"holds no return: every pixel is 0 or at least max_range_m {max_range:g} m"
    else:
        return image
    raise InputError("INPUT", where, reason)


def scanner_and_robot(saved: Any) -> tuple[Any, dict | None]:
    """The model file's scanner (the paper's if not recorded) and robot (a dict, or None)."""
    from afford.geometry import ScannerSpec
    from afford.sensors import is_sensor, sensor_from_dict

    scanner_dict = None if saved is None else saved.model.scanner
    if scanner_dict is None:
        scanner = ScannerSpec()
    elif is_sensor(scanner_dict):
        scanner = scanner_dict
    else:
        scanner = sensor_from_dict(scanner_dict, where="model.scanner")
    return scanner, None if saved is None else saved.provenance.get("robot")


def project_message(
    bag: Path, message: Any, *, scanner: Any, pose: Any, intrinsics: Any, fov: Any
) -> tuple[Any, Any]:
    """(ProjectedImage, the intrinsics used) of one :class:`afford.io.bags.SensorMessage`.

    A depth image without ``intrinsics`` takes them from the ``camera_info`` beside its topic.

    Raises
    ------
    InputError
        ``--intrinsics`` for a depth topic with neither.
    """
    from afford.sensors.depth import Intrinsics

    if message.kind == "depth" and intrinsics is None:
        from afford.io.bags import camera_intrinsics

        found = camera_intrinsics(bag, message.topic, field="INPUT")
        if found is not None:
            intrinsics = Intrinsics(fx_px=found.fx, fy_px=found.fy, cx_px=found.cx, cy_px=found.cy)
    projected = project_sensor_message(
        message, scanner=scanner, pose=pose, intrinsics=intrinsics, fov=fov
    )
    return projected, intrinsics


def project_sensor_message(
    message: Any, *, scanner: Any, pose: Any, intrinsics: Any, fov: Any
) -> Any:
    """The ProjectedImage of one :class:`afford.io.bags.SensorMessage` (a bag's, or one
    received live by ``afford live``): a cloud, or a depth image with ``intrinsics`` (None: the
    model camera's own, for an image of its size).

    Raises
    ------
    InputError
        ``--intrinsics`` for a depth image that needs them and has none.
    """
    from afford.sensors.depth import range_image_from_depth

    if message.kind == "points":
        return project_points_for(message.points, scanner=scanner, pose=pose, fov=fov)
    if _own_image(scanner):
        # A camera model's own size needs no intrinsics (its own are taken).
        from afford.sensors.sensor_images import sensor_image_from_depth

        return sensor_image_from_depth(
            message.depth, scanner, intrinsics, pose=pose, encoding=message.encoding
        )
    if intrinsics is None:
        raise InputError(
            "--intrinsics",
            f"none, for {message.topic}",
            "must be given (fx,fy,cx,cy in pixels): the depth topic has no camera_info beside it",
        )
    return range_image_from_depth(
        message.depth, intrinsics, scanner=scanner, pose=pose, encoding=message.encoding
    )


def prediction_rows(saved: Any, projected: Any) -> tuple[list[dict[str, Any]], Any]:
    """Each behaviour's row (``behaviour``, ``name``, ``rotation_deg``, ``afforded`` True /
    False / None, ``margin`` or None) and the masked predictions."""
    names = saved.provenance["behaviour_names"]
    if projected.n_returns == 0:
        # A bag's message with no return (a blinded frame): every behaviour unknown, as the
        # sensor saw nothing; a single file with none is refused before (check_returns).
        hidden = np.ones(len(names), dtype=bool)
        predicted = np.ma.MaskedArray(np.zeros(len(names), dtype=bool), mask=hidden)
        margins = np.ma.MaskedArray(np.zeros(len(names)), mask=hidden)
    else:
        predicted, margins = saved.model.predict_image(
            projected.image, coverage=projected.coverage, return_margins=True
        )
    rotations = saved.provenance["rotation_deg"]
    afforded, margin = predicted.tolist(), margins.tolist()
    rows = [
        {
            "behaviour": b,
            "name": names[b],
            "rotation_deg": rotations[b],
            "afforded": afforded[b],
            "margin": margin[b],
        }
        for b in range(len(afforded))
    ]
    return rows, predicted


def save_picture(path: Path, projected: Any, rows: list[dict[str, Any]], scanner: Any) -> None:
    """The range image (pixels not covered left blank) with every behaviour's heading: afforded
    (green), not (red), unknown (grey)."""
    from afford.learning.plot import save_prediction_figure

    save_prediction_figure(path, projected.image, rows, scanner, coverage=projected.coverage)


def json_line(rows: list[dict[str, Any]], coverage: np.ndarray | None, **fields: Any) -> str:
    """One JSON line: ``fields``, ``afforded`` (true / false / null), ``margin``, ``coverage``
    (the fraction of the image covered)."""
    return json.dumps(
        {
            **fields,
            "afforded": [row["afforded"] for row in rows],
            "margin": [row["margin"] for row in rows],
            "coverage": 1.0 if coverage is None else round(float(coverage.mean()), 6),
        }
    )


def projection_details(projected: Any) -> dict[str, Any]:
    """The projection's coverage, counts and field of view, JSON-ready."""
    fov = projected.field_of_view
    return {
        "coverage_fraction": round(float(projected.coverage.mean()), 6),
        "n_points": projected.n_points,
        "n_returns": projected.n_returns,
        "n_invalid": projected.n_invalid,
        "n_outside": projected.n_outside,
        "field_of_view": None
        if fov is None
        else {"azimuth_deg": list(fov.azimuth_deg), "elevation_deg": list(fov.elevation_deg)},
    }


def write_lines(out: str | os.PathLike, lines: list[str]) -> None:
    """Write JSON lines atomically (whole, or not at all)."""
    from afford._files import atomic_write_text

    atomic_write_text(out, "".join(line + "\n" for line in lines))


def check_png_folder(png: str | os.PathLike, overwrite: bool) -> Path:
    """A bag's ``--png`` folder: new, or (with ``--overwrite``) one holding only pictures.

    Raises
    ------
    InputError
        Its parent missing or not writable; a file there; a folder without ``--overwrite``, or
        holding anything but ``.png`` files.
    """
    from afford._files import path_kind
    from afford.commands.outputs import check_writable_folder

    path = Path(png)
    kind = path_kind(path)
    if kind is None:
        if not path.parent.is_dir():
            raise InputError("--png", str(path), "its folder does not exist")
        check_writable_folder(path, field="--png")
        return path
    if kind != "folder":
        raise InputError("--png", str(path), f"is a {kind}; a bag's --png is a folder")
    if not overwrite:
        raise InputError("--png", str(path), "exists; give --overwrite to replace it")
    strangers = [p.name for p in path.iterdir() if p.suffix.lower() != ".png" or p.is_dir()]
    if strangers:
        raise InputError("--png", str(path), f"holds other files ({strangers[0]}); not replaced")
    return path


def predict_bag(
    saved: Any,
    bag: Path,
    *,
    topic: str | None,
    pose: Any,
    intrinsics: Any,
    fov: Any,
    out: str | os.PathLike | None,
    png: Path | None,
    progress: Callable[[int, int, str], None] | None = None,
    write_line: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Predict on every message of a bag's sensor topic, streamed.

    Each message gives one JSON line (``stamp_ns``, ``topic``, ``frame_id``, ``afforded``,
    ``margin``, ``coverage``): to ``write_line`` as it comes where ``out`` is None, else all to
    ``out`` at the end (atomically); ``png`` (checked by :func:`check_png_folder`) is built
    beside its place and swapped in at the end, so a bag that fails part way leaves nothing.

    Returns
    -------
    dict (JSON-ready)
        ``input``, ``topic``, ``n_messages``, ``n_all_known`` (messages with every behaviour
        known), ``n_no_return`` (messages with no return: every behaviour unknown), per
        behaviour ``known_rate`` and ``afforded_rate`` (over the known), ``out``, ``png``,
        ``seconds``, ``messages_per_s``, ``streamed``.
    """
    from afford.commands.flags import named_as_flags
    from afford.io import bags

    scanner, _ = scanner_and_robot(saved)
    started = time.perf_counter()
    names = saved.provenance["behaviour_names"]
    known = np.zeros(len(names), dtype=np.int64)
    afforded = np.zeros(len(names), dtype=np.int64)
    n_all_known = n_no_return = n = 0
    chosen, lines = topic, []
    staging = None
    if png is not None:
        staging = Path(tempfile.mkdtemp(dir=png.parent, prefix=f".{png.name}."))
    try:
        with named_as_flags({"topic": "--topic"}):
            total = bags.count_messages(bag, topic, field="INPUT")
            for message in bags.iter_sensor_messages(bag, topic=topic, field="INPUT"):
                chosen = message.topic
                projected, intrinsics = project_message(
                    bag, message, scanner=scanner, pose=pose, intrinsics=intrinsics, fov=fov
                )
                rows, predicted = prediction_rows(saved, projected)
                line = json_line(
                    rows,
                    projected.coverage,
                    stamp_ns=message.stamp_ns,
                    topic=message.topic,
                    frame_id=message.frame_id,
                )
                if out is None and write_line is not None:
                    write_line(line)
                else:
                    lines.append(line)
                mask = np.ma.getmaskarray(predicted)
                known += ~mask
                afforded += np.ma.filled(predicted, False)
                n_all_known += int(not mask.any())
                n_no_return += int(projected.n_returns == 0)
                if staging is not None:
                    save_picture(
                        staging / f"{n:06d}_{message.stamp_ns}.png", projected, rows, scanner
                    )
                n += 1
                if progress is not None:
                    progress(n, total, chosen)
        if out is not None:
            write_lines(out, lines)
        if staging is not None:
            from afford._files import move_folder_into_place

            old = move_folder_into_place(staging, png, replace=True)
            staging = None
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    seconds = time.perf_counter() - started
    return {
        "input": str(bag),
        "topic": chosen,
        "n_messages": n,
        "n_all_known": n_all_known,
        "n_no_return": n_no_return,
        "behaviours": [
            {
                "name": names[b],
                "known_rate": round(known[b] / n, 6) if n else None,
                "afforded_rate": round(afforded[b] / known[b], 6) if known[b] else None,
            }
            for b in range(len(names))
        ],
        "out": None if out is None else str(out),
        "png": None if png is None else str(png),
        "seconds": round(seconds, 3),
        "messages_per_s": round(n / seconds, 2) if seconds > 0 else None,
        "streamed": out is None and write_line is not None,
    }
