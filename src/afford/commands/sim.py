"""``afford scene``, ``afford simulate`` and ``afford scan``: glue between files and the simulator.

Each command checks its outputs before any work (bad input leaves no files), reads scenes
through :mod:`afford.io.scenes`, calls the domain (:mod:`afford.sim`) and writes its outputs
through :mod:`afford.io` and the picture modules; it returns plain data for ``--json``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

from afford._files import atomic_savefig
from afford._version import versions
from afford.commands.flags import named_as_flags
from afford.commands.messages import literal
from afford.commands.options import SENSOR_HELP, JsonFlag
from afford.commands.outputs import check_outputs, check_seed
from afford.commands.params import parse_sampler_params
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.io.scenes import load_scene, save_scene
from afford.sensors import sensor_to_dict
from afford.sim.robot import RobotSpec
from afford.sim.scene import Scene

if TYPE_CHECKING:
    from afford.sim.episode import EpisodeResult
    from afford.sim.world import SimConfig

__all__ = [
    "register",
    "SCENE_FLAGS",
    "scene_command",
    "simulate_command",
    "scan_command",
    "episode_summary",
    "save_range_view",
    "print_outcomes",
]


#: The flag of each field the scene samplers may name in an error.
SCENE_FLAGS = {"sampler": "--sampler", "seed": "--seed", "params": "--param"}


def _outputs_free(paths: dict[str, Any], overwrite: bool) -> None:
    """Check every output before anything is written, so bad input leaves no files."""
    check_outputs(paths, overwrite=overwrite)


def scene_command(
    *,
    sampler: str,
    seed: int,
    out: str | os.PathLike,
    png: str | os.PathLike | None = None,
    param: Sequence[str] = (),
    overwrite: bool = False,
) -> dict[str, Any]:
    """Sample a scene, write it as JSON (and optionally a top view PNG); return its dict.

    Raises
    ------
    InputError
        For a bad sampler, parameter or seed, or an output that exists without ``overwrite``.
    """
    from afford.sim.plot import save_top_view
    from afford.sim.samplers import sample_scene

    with named_as_flags(SCENE_FLAGS):
        overrides = parse_sampler_params(list(param), sampler)
        scene = sample_scene(sampler, seed=seed, params=overrides)
    # Both outputs (a picture's extension too) before either is written.
    _outputs_free({"--out": out, "--png": png}, overwrite)
    save_scene(scene, out, overwrite=overwrite)
    if png is not None:
        save_top_view(scene, png, overwrite=overwrite)
    return scene.to_dict()


def episode_summary(scene: Scene, result: EpisodeResult, seed: int) -> dict[str, Any]:
    """Plain-data summary of one episode (what ``afford simulate --json`` prints)."""
    from afford.sim.episode import EFFECT_NAMES

    return {
        "seed": int(seed),
        "n_objects": len(scene.objects),
        "behaviours": [b.as_dict() for b in result.behaviours],
        "n_success": int(result.success.sum()),
        "effect_names": list(EFFECT_NAMES),
        "versions": versions(),
    }


def simulate_command(
    scene_path: str | os.PathLike,
    *,
    seed: int = 0,
    png: str | os.PathLike | None = None,
    overwrite: bool = False,
    robot: RobotSpec | None = None,
    sim: SimConfig | None = None,
) -> dict[str, Any]:
    """Run the seven behaviours in the scene of ``scene_path``; optionally draw them.

    Returns
    -------
    dict
        :func:`episode_summary`: per behaviour success, reason and the effect.
    """
    from afford.sim.episode import run_episode
    from afford.sim.plot import save_outcome_view

    check_seed(seed)
    scene = load_scene(scene_path)
    _outputs_free({"--png": png}, overwrite)
    result = run_episode(scene, seed=seed, robot=robot, sim=sim)
    if png is not None:
        save_outcome_view(scene, result, png)
    return episode_summary(scene, result, seed)


def save_range_view(
    image: np.ndarray, path: str | os.PathLike, scanner: ScannerSpec, *, title: str = ""
) -> Path:
    """Picture of a range image (with the feature grid drawn over a down-scaled one)."""
    from matplotlib.figure import Figure

    from afford.perception import FeatureConfig
    from afford.perception.plot import draw_range_image

    figure = Figure(figsize=(6.0, 5.2))
    ax = figure.add_subplot()
    grid = FeatureConfig(image_shape=image.shape) if image.shape == scanner.image_shape else None
    artist = draw_range_image(ax, image, scanner, feature_config=grid)
    figure.colorbar(artist, ax=ax, shrink=0.8, label="range (m); grey: no return")
    if title:
        ax.set_title(title)
    figure.tight_layout()
    return atomic_savefig(path, figure, dpi=130)


def scan_command(
    scene_path: str | os.PathLike,
    *,
    out: str | os.PathLike,
    png: str | os.PathLike | None = None,
    raw: bool = False,
    seed: int = 0,
    overwrite: bool = False,
    robot: RobotSpec | None = None,
    scanner: Any = None,
    sim: SimConfig | None = None,
    sensor: str | None = None,
) -> dict[str, Any]:
    """Scan the scene of ``scene_path`` from the robot's settled start pose; write the image.

    Writes ``out`` (``.npy``, float32 metres: 360 x 360, or 720 x 720 with ``raw``; a lidar's
    or a camera's own image with ``sensor``) and, optionally, a picture.
    ``sensor``: a preset's name or a sensor JSON file (:func:`afford.sensors.read_sensor`).
    """
    from afford.io.range_images import save_range_image
    from afford.sim.scanner import scan
    from afford.sim.world import World

    check_seed(seed)
    if sensor is not None:
        from afford.sensors import read_sensor

        scanner = read_sensor(sensor)
    scanner = scanner or ScannerSpec()
    if not isinstance(scanner, ScannerSpec):
        from afford.sim.sensor_rays import check_mount

        check_mount(scanner, robot)
        if raw:
            raise InputError("--raw", True, "only the KURT3D's scan has a raw grid")
    scene = load_scene(scene_path)
    _outputs_free({"--out": out, "--png": png}, overwrite)
    world = World(scene, robot=robot, sim=sim)
    world.settle()
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    if isinstance(scanner, ScannerSpec):
        image = scan(world, scanner, rng=rng, raw=raw)
    else:
        from afford.sim.sensor_rays import scan_sensor

        image = scan_sensor(world, scanner, rng)
    if png is not None:  # the picture first: if drawing fails, no image is left behind
        save_range_view(
            image, png, scanner, title=f"range image ({image.shape[0]} x {image.shape[1]}, m)"
        )
    save_range_image(out, image, overwrite=overwrite)
    valid = image < scanner.max_range_m
    return {
        "out": str(out),
        "shape": list(image.shape),
        "dtype": str(image.dtype),
        "returns_fraction": float(valid.mean()),
        "min_range_m": float(image[valid].min()) if valid.any() else None,
        "max_return_m": float(image[valid].max()) if valid.any() else None,
        "scanner": sensor_to_dict(scanner),
        "seed": int(seed),
        "versions": versions(),
    }


def print_outcomes(result: dict, literal) -> None:
    """Print the seven behaviours' outcomes of ``afford simulate`` as a table (``literal``:
    the CLI's escaping of values)."""
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    table = Table(title=Text(f"seven behaviours (seed {result['seed']})"))
    for column in ("behaviour", "rotate (deg)", "outcome", "forward (m)", "rotation (deg)", "why"):
        table.add_column(column, justify="right")
    for b in result["behaviours"]:
        table.add_row(
            Text(str(b["behaviour"])),
            Text(f"{b['rotate_deg']:+.0f}"),
            Text("success", style="green") if b["success"] else Text("fail", style="red"),
            Text(f"{b['forward_m']:.3f}"),
            Text(f"{b['rotation_deg']:+.1f}"),
            Text(literal(str(b["reason"]))),
        )
    Console(markup=False, emoji=False, highlight=False).print(table)


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford scene``, ``afford simulate`` and ``afford scan`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command()
    def scene(
        sampler: Annotated[
            str,
            typer.Option(
                help="clutter, hanging, ramp, ramp-ascent, gap, simple, furniture, office or "
                "office-ahead."
            ),
        ],
        out: Annotated[str, typer.Option(help="Scene JSON to write.")],
        seed: Annotated[int, typer.Option(help="Random seed (the only source of randomness).")] = 0,
        png: Annotated[str | None, typer.Option(help="Also draw the scene from above.")] = None,
        param: Annotated[
            list[str] | None, typer.Option(help="Override a sampler parameter: key=value.")
        ] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Sample a random scene and write it as JSON (docs/scenes.md)."""
        result = scene_command(
            sampler=sampler, seed=seed, out=out, png=png, param=param or (), overwrite=overwrite
        )
        emit(
            result, as_json, lambda r: print(f"{out}: {r['sampler']}, {len(r['objects'])} objects")
        )

    @app.command()
    def simulate(
        scene_path: Annotated[str, typer.Argument(metavar="SCENE", help="Scene JSON file.")],
        seed: Annotated[int, typer.Option(help="Seed of the range noise.")] = 0,
        png: Annotated[str | None, typer.Option(help="Draw the scene and the seven paths.")] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace an existing picture.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Run the seven move behaviours in a scene; print success, displacement and rotation."""
        result = simulate_command(scene_path, seed=seed, png=png, overwrite=overwrite)
        emit(result, as_json, lambda r: print_outcomes(r, literal))

    @app.command()
    def scan(
        scene_path: Annotated[str, typer.Argument(metavar="SCENE", help="Scene JSON file.")],
        out: Annotated[str, typer.Option(help="Range image to write (.npy, float32 metres).")],
        png: Annotated[str | None, typer.Option(help="Also write a picture of it.")] = None,
        raw: Annotated[bool, typer.Option(help="Write the raw 720 x 720 scan.")] = False,
        seed: Annotated[int, typer.Option(help="Seed of the range noise.")] = 0,
        sensor: Annotated[str | None, typer.Option(help=SENSOR_HELP)] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Take a 3D range scan of a scene from the robot's start pose."""
        result = scan_command(
            scene_path, out=out, png=png, raw=raw, seed=seed, overwrite=overwrite, sensor=sensor
        )
        emit(
            result,
            as_json,
            lambda r: print(
                f"{r['out']}: {r['shape'][0]} x {r['shape'][1]} {r['dtype']}, "
                f"{100 * r['returns_fraction']:.1f} % returns, nearest {r['min_range_m']:.3f} m"
            ),
        )
