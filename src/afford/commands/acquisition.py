"""``afford scan``, ``afford explore`` and ``afford sensor``: the commands that take data with
a sensor, their flags and their text.

Defined here and added to the CLI by :func:`register` (``afford.cli`` would grow past 500
lines with their options). ``--sensor NAME|FILE`` is a preset of :mod:`afford.sensors` or a
sensor JSON file; without it, the paper's KURT3D scanner.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any

import typer

from afford.commands.messages import literal

__all__ = ["register", "SENSOR_HELP"]

SENSOR_HELP = "Sensor: a preset (afford sensor list) or a sensor JSON file (default: kurt3d)."
JsonOption = Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout.")]


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``scan``, ``explore`` and the ``sensor`` group to ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command()
    def scan(
        scene_path: Annotated[str, typer.Argument(metavar="SCENE", help="Scene JSON file.")],
        out: Annotated[str, typer.Option(help="Range image to write (.npy, float32 metres).")],
        png: Annotated[str | None, typer.Option(help="Also write a picture of it.")] = None,
        raw: Annotated[bool, typer.Option(help="Write the raw 720 x 720 scan.")] = False,
        seed: Annotated[int, typer.Option(help="Seed of the range noise.")] = 0,
        sensor: Annotated[str | None, typer.Option(help=SENSOR_HELP)] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
        as_json: JsonOption = False,
    ) -> None:
        """Take a 3D range scan of a scene from the robot's start pose."""
        from afford.commands.sim import scan_command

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

    @app.command()
    def explore(
        sampler: Annotated[
            str, typer.Option(help="Scene sampler: clutter, hanging, ramp, gap, ...")
        ],
        episodes: Annotated[int, typer.Option(help="Number of episodes (the paper: 5000).")],
        out: Annotated[str, typer.Option(help="Dataset directory to write (a zarr v3 store).")],
        seed: Annotated[int, typer.Option(help="Global seed; episode k depends on (seed, k).")] = 0,
        workers: Annotated[
            int | None, typer.Option(help="Parallel workers (default: cores; at most 4 per core).")
        ] = None,
        backend: Annotated[str, typer.Option(help="local (process pool) or ray.")] = "local",
        ray_address: Annotated[
            str | None,
            typer.Option(help="Ray cluster: auto or an address (default: a local Ray)."),
        ] = None,
        param: Annotated[
            list[str] | None, typer.Option(help="Override a sampler parameter: key=value.")
        ] = None,
        sensor: Annotated[str | None, typer.Option(help=SENSOR_HELP)] = None,
        block_size: Annotated[
            int | None,
            typer.Option(
                help="Episodes per block and chunk (default: 16; active: the largest divisor "
                "of --round up to 16; at most 1024)."
            ),
        ] = None,
        resume: Annotated[bool, typer.Option(help="Continue an interrupted run.")] = False,
        overwrite: Annotated[bool, typer.Option(help="Replace an existing dataset.")] = False,
        strategy: Annotated[
            str,
            typer.Option(
                help="random (Algorithm 1) or active: episodes where the model is unsure."
            ),
        ] = "random",
        round_size: Annotated[
            int | None,
            typer.Option("--round", help="Active: episodes per round (default: 256)."),
        ] = None,
        pool: Annotated[
            int | None,
            typer.Option(help="Active: candidate scenes scanned per round (default: 2 x --round)."),
        ] = None,
        reselect_every: Annotated[
            int | None,
            typer.Option(
                help="Active: rounds between ReliefF's feature re-selections (default: 4)."
            ),
        ] = None,
        as_json: JsonOption = False,
    ) -> None:
        """Explore (Algorithm 1): run episodes, store the interaction repository (docs/dataset.md).

        With --sensor, the scans are that sensor's and the features are laid over its image.
        With --strategy active, each round after the first spends its episodes on the most
        uncertain of a pool of scanned scenes (docs/exploration.md).
        """
        from afford.commands.data import explore_command, render_explore, with_rate
        from afford.data import ExplorationInterrupted

        bar, update = progress_bar("exploring")
        try:
            with bar:
                result = explore_command(
                    sampler=sampler,
                    episodes=episodes,
                    seed=seed,
                    out=out,
                    workers=workers,
                    backend=backend,
                    ray_address=ray_address,
                    param=param or (),
                    block_size=block_size,
                    resume=resume,
                    overwrite=overwrite,
                    progress=with_rate(update),
                    sensor=sensor,
                    strategy=strategy,
                    round_size=round_size,
                    pool=pool,
                    reselect_every=reselect_every,
                )
        except ExplorationInterrupted as stop:
            console.print(literal(str(stop)), soft_wrap=True)
            raise
        emit(result, as_json, lambda r: print(render_explore(r)))

    from afford.commands import sensor_cli

    sensor_cli.register(app, emit=emit)
