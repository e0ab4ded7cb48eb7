"""``afford sensor list`` and ``afford sensor info NAME|FILE``: the sensors a robot can carry.

``list`` shows the presets (:mod:`afford.sensors.presets`); ``info`` reads a preset or a sensor
JSON file (:func:`afford.sensors.read_sensor`), describes what it sees from the KURT3D-like
robot on an empty flat floor (:func:`afford.sim.sensor_view.describe_sensor`) and, with
``--png``, draws it (:func:`afford.sim.sensor_plot.sensor_figure`). The picture is checked before
any work (an existing one is refused without ``--overwrite``) and written atomically; bad
input writes nothing. Added to the CLI by :func:`register`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Annotated, Any

import typer

from afford._files import atomic_savefig
from afford.commands.options import JsonOption
from afford.commands.outputs import check_outputs
from afford.sensors import PRESET_NOTES, PRESETS, read_sensor, sensor_kind
from afford.sim.robot import RobotSpec
from afford.sim.sensor_view import describe_sensor, rays_per_frame

__all__ = [
    "list_command",
    "info_command",
    "render_list",
    "render_info",
    "register",
]


def list_command() -> list[dict[str, Any]]:
    """Every preset: ``name``, ``kind``, ``image_shape``, ``rays_per_frame``, ``note``."""
    rows = []
    for name in PRESETS:
        sensor = read_sensor(name)
        rows.append(
            {
                "name": name,
                "kind": sensor_kind(sensor),
                "image_shape": list(sensor.image_shape),
                "rays_per_frame": rays_per_frame(sensor),
                "note": PRESET_NOTES.get(name, ""),
            }
        )
    return rows


def info_command(
    name_or_path: str | os.PathLike,
    *,
    png: str | os.PathLike | None = None,
    overwrite: bool = False,
    robot: RobotSpec | None = None,
) -> dict[str, Any]:
    """Describe a preset or a sensor file (and draw it to ``png``).

    Returns
    -------
    dict
        ``name`` (as given), :func:`~afford.sim.sensor_view.describe_sensor`'s keys, and
        ``png`` (the picture written, or None).

    Raises
    ------
    InputError
        An unknown preset or a bad sensor file (naming ``NAME``), or a ``--png`` that exists
        (without ``overwrite``), has no picture format or cannot be written: nothing written.
    """
    name = os.fspath(name_or_path)
    sensor = read_sensor(name, field="NAME")
    check_outputs({"--png": png}, overwrite=overwrite)
    robot = robot or RobotSpec()
    result = {"name": name, **describe_sensor(sensor, robot)}
    written = None
    if png is not None:
        from afford.sim.sensor_plot import sensor_figure

        written = str(atomic_savefig(png, sensor_figure(sensor, robot, name=name), dpi=110))
    result["png"] = written
    return result


def render_list(rows: list[dict[str, Any]]) -> str:
    """One line a preset: name, kind, image, rays per frame, note."""
    table = [
        (r["name"], r["kind"], " x ".join(map(str, r["image_shape"])), str(r["rays_per_frame"]))
        for r in rows
    ]
    header = ("name", "kind", "image", "rays/frame")
    widths = [max(len(x[i]) for x in [header, *table]) for i in range(4)]

    def line(cells: tuple[str, ...], note: str) -> str:
        name, kind, image, rays = cells
        return (
            f"{name:<{widths[0]}}  {kind:<{widths[1]}}  {image:>{widths[2]}}  "
            f"{rays:>{widths[3]}}  {note}"
        ).rstrip()

    lines = [line(header, "note")]
    lines += [line(cells, r["note"]) for cells, r in zip(table, rows, strict=True)]
    return "\n".join(lines)


def _metres(value: float | None, none: str) -> str:
    return none if value is None else f"{value:.2f} m"


def render_info(result: dict[str, Any]) -> str:
    """``afford sensor info``'s result for people."""
    r = result
    shape = " x ".join(map(str, r["image_shape"]))
    raw = " x ".join(map(str, r["raw_shape"]))
    rays = f"{r['rays_per_frame']} rays per frame"
    if r["raw_shape"] != r["image_shape"]:
        rays += f" ({raw}, averaged to the image)"
    x, y, z = r["origin_m"]
    h0, h1 = r["horizontal_fov_deg"]
    v0, v1 = r["vertical_fov_deg"]
    body = (
        "its image holds the robot's body"
        + f" ({100 * r['body_returns_fraction']:.1f} % of the pixels)"
        if r["body_in_image"]
        else "its rays never see the robot"
    )
    label = r["name"] if r["name"] == r["kind"] else f"{r['name']} ({r['kind']})"
    lines = [
        f"{label}: image {shape}, {rays}",
        f"  origin: x {x:.3f}, y {y:.3f}, z {z:.3f} m (base frame); range {r['max_range_m']:g} m",
        f"  field of view: azimuth {h0:.1f} .. {h1:.1f} deg, elevation {v0:.1f} .. {v1:.1f} deg",
        f"  lowest ray meets the floor {_metres(r['lowest_ray_floor_m'], 'never (within range)')}"
        " ahead of the base origin",
        f"  nearest floor seen: {_metres(r['nearest_floor_m'], 'none')}; "
        f"{100 * r['floor_returns_fraction']:.1f} % of the rays meet the floor",
        f"  floor ahead unseen: {_metres(r['blind_zone_m'], 'all of it')} past the front face "
        f"({r['strip_width_m']:.3f} m wide strip)",
        f"  feature grid covers {100 * r['grid_coverage']:.1f} % of the image; {body}",
    ]
    if r.get("png"):
        lines.append(f"  picture: {r['png']}")
    return "\n".join(lines)


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford sensor list`` and ``afford sensor info`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result (:mod:`afford.cli`'s; the progress bar and
    the console are not used).
    """
    sensor_app = typer.Typer(
        name="sensor",
        help="The sensors a robot can carry: the presets, and what one sees from the robot.",
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
    )

    @sensor_app.command("list")
    def list_(as_json: JsonOption = False) -> None:
        """List the sensor presets: kind, image shape, rays per frame."""
        emit(list_command(), as_json, lambda rows: print(render_list(rows)))

    @sensor_app.command("info")
    def info(
        name: Annotated[
            str, typer.Argument(metavar="NAME|FILE", help="A preset's name or a sensor JSON file.")
        ],
        png: Annotated[
            str | None, typer.Option(help="Draw the robot, the sensor and its rays.")
        ] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace an existing --png.")] = False,
        as_json: JsonOption = False,
    ) -> None:
        """What a sensor sees from the robot: field of view, floor reach, blind zone."""
        result = info_command(name, png=png, overwrite=overwrite)
        emit(result, as_json, lambda r: print(render_info(r)))

    app.add_typer(sensor_app, name="sensor")
