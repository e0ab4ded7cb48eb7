"""``afford explore`` and ``afford info``: glue and text for the exploration datasets.

Glue only: ``--param key=value`` strings are parsed here (by the samplers' parameter types,
:mod:`afford.commands.params`) before :func:`afford.data.explore` gets a dict; datasets are opened
through :func:`afford.io.datasets.open_dataset`; the summary is :mod:`afford.data.summary`'s, the
picture :mod:`afford.data.plot`'s; the text for people is rendered here.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from typing import Annotated, Any

import typer

from afford._files import atomic_savefig, check_writable
from afford.commands.flags import named_as_flags
from afford.commands.messages import literal
from afford.commands.options import SENSOR_HELP, JsonFlag
from afford.commands.params import parse_sampler_params
from afford.data import ExplorationInterrupted, explore, summarise_dataset
from afford.data.plot import dataset_figure
from afford.errors import InputError
from afford.io.datasets import describe_episodes, open_dataset

__all__ = [
    "register",
    "EXPLORE_FLAGS",
    "explore_command",
    "info_command",
    "explore_params",
    "render_explore",
    "render_info",
    "with_rate",
]

#: ``progress(done, total, message)``, as :func:`afford.data.explore` calls it.
Progress = Callable[[int, int, str], None]


def explore_params(items: Sequence[str], sampler: str) -> dict[str, Any]:
    """``--param`` strings as typed parameters of ``sampler`` (:mod:`afford.commands.params`).

    An unknown sampler gives no parameters here: :func:`afford.data.explore` then refuses the
    sampler itself, naming the known ones (as 0.2.0 did, before looking at the parameters).

    Raises
    ------
    InputError
        A malformed item, an unknown parameter, or a value that does not convert
        (``--param max_objects=x``).
    """
    from afford.sim.samplers import SAMPLERS

    if sampler not in SAMPLERS:
        return {}
    return parse_sampler_params(list(items), sampler)


def with_rate(progress: Progress) -> Progress:
    """``progress`` with the episodes per second of this call appended to the message."""
    started = time.perf_counter()
    first: list[int] = []

    def update(done: int, total: int, message: str) -> None:
        if not first:
            first.append(done)
        elapsed = time.perf_counter() - started
        ran = done - first[0]
        rate = f"{ran / elapsed:5.1f} ep/s" if ran and elapsed > 0 else "  -- ep/s"
        progress(done, total, f"{message} {rate}")

    return update


#: The flag of each field :func:`afford.data.explore` may name in an error.
EXPLORE_FLAGS = {
    "sampler": "--sampler",
    "seed": "--seed",
    "episodes": "--episodes",
    "n_episodes": "--episodes",
    "workers": "--workers",
    "backend": "--backend",
    "block_size": "--block-size",
    "params": "--param",
    "strategy": "--strategy",
    "round_size": "--round",
    "pool": "--pool",
    "reselect_every": "--reselect-every",
}


def explore_command(
    *,
    sampler: str,
    episodes: int,
    out: str | os.PathLike,
    seed: int = 0,
    workers: int | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    param: Sequence[str] = (),
    block_size: int | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: Progress | None = None,
    sensor: str | None = None,
    strategy: str = "random",
    round_size: int | None = None,
    pool: int | None = None,
    reselect_every: int | None = None,
    first_round_from: str | None = None,
) -> dict[str, Any]:
    """``afford explore``: parse ``--param`` and ``--sensor`` and run :func:`afford.data.explore`.

    ``sensor``: a preset's name or a sensor JSON file (:func:`afford.sensors.read_sensor`);
    the features are then laid over its own image (``FeatureConfig.image_shape``).
    ``strategy``, ``round_size``, ``pool``, ``reselect_every``: ``--strategy``, ``--round``,
    ``--pool``, ``--reselect-every`` (:mod:`afford.data.active`); ``first_round_from``:
    ``--first-round-from`` (:mod:`afford.data.donor`).

    Returns
    -------
    dict
        :func:`afford.data.explore`'s summary.
    """
    configs: dict[str, Any] = {}
    if sensor is not None:
        from afford.geometry import ScannerSpec
        from afford.perception import FeatureConfig
        from afford.sensors import read_sensor

        chosen = read_sensor(sensor)
        if not isinstance(chosen, ScannerSpec):
            from afford.sim.sensor_rays import check_mount

            check_mount(chosen)
        configs = {"scanner": chosen, "features": FeatureConfig(image_shape=chosen.image_shape)}
    with named_as_flags(EXPLORE_FLAGS):
        return explore(
            **configs,
            sampler=sampler,
            episodes=episodes,
            seed=seed,
            out=out,
            workers=workers,
            backend=backend,
            ray_address=ray_address,
            params=explore_params(param, sampler),
            block_size=block_size,
            resume=resume,
            overwrite=overwrite,
            progress=progress,
            strategy=strategy,
            round_size=round_size,
            pool=pool,
            reselect_every=reselect_every,
            first_round_from=first_round_from,
        )


def info_command(
    path: str | os.PathLike,
    *,
    png: str | os.PathLike | None = None,
    overwrite: bool = False,
    verify: bool = False,
) -> dict[str, Any]:
    """``afford info``: summarise the dataset at ``path``; optionally verify it, save its picture.

    Parameters
    ----------
    path : path
        An exploration dataset.
    png : path, optional
        Where to save :func:`afford.data.plot.dataset_figure` (refused if it exists, unless
        ``overwrite``).
    overwrite : bool
        Replace an existing ``png``.
    verify : bool
        Read every chunk first (:meth:`afford.io.datasets.Dataset.verify`); damaged chunks are
        an :class:`InputError` listing every array and episode affected.

    Returns
    -------
    dict
        :func:`afford.data.summarise_dataset`'s summary; with ``png``, also ``"png"``: its path;
        with ``verify``, also ``"integrity"``: ``checksummed`` and ``chunks_read``.
    """
    ds = open_dataset(path)
    integrity = ds.verify() if verify else None
    if integrity is not None and integrity["corrupt"]:
        damaged = "; ".join(
            f"{name!r} in {describe_episodes(episodes)}"
            for name, episodes in integrity["corrupt"].items()
        )
        raise InputError("dataset", str(path), f"is corrupt: damaged chunks of {damaged}")
    summary = summarise_dataset(ds)
    if integrity is not None:
        summary["integrity"] = {
            "checksummed": integrity["checksummed"],
            "chunks_read": integrity["chunks_read"],
        }
    if png is not None:
        target = check_writable(png, overwrite=overwrite, field="--png")
        atomic_savefig(target, dataset_figure(ds), dpi=110)
        summary["png"] = str(target)
    return summary


def _balance_lines(rates: dict[str, Any]) -> list[str]:
    lines = []
    for name, value in rates.items():
        if isinstance(value, dict):
            rate = value["success_rate"]
            counts = f"  ({value['success']} success / {value['fail']} fail)"
        else:
            rate, counts = value, ""
        shown = "   n/a" if rate is None else f"{100 * rate:5.1f}%"
        lines.append(f"  {name:>8}: {shown} success{counts}")
    return lines


def render_explore(summary: dict[str, Any]) -> str:
    """The summary of :func:`afford.data.explore` as text for people."""
    head = (
        f"{summary['path']}: {summary['done']}/{summary['episodes']} episodes done "
        f"({summary['episodes_run']} run now in {summary['wall_time_s']:.1f} s, "
        f"{summary['episodes_per_s'] or 0:.2f} episodes/s, {summary['backend']} x "
        f"{summary['workers']}); dataset {summary['dataset_id']}"
    )
    notes = [
        f"note: remove {item['path']} yourself if no afford run uses it ({item['why']})"
        for item in summary.get("leftovers", [])
    ]
    lines = [head]
    if summary.get("strategy") == "active":
        settings = summary["exploration"]
        lines.append(
            f"  active exploration: {summary['rounds']} rounds of {settings['round']} episodes, "
            f"pool {settings['pool']}, ReliefF every {settings['reselect_every']} rounds"
        )
        if summary.get("first_round_from"):
            lines.append(f"  its first round copied from {summary['first_round_from']}")
    return "\n".join([*lines, *_balance_lines(summary["success_rate"]), *notes])


def _exploration_lines(exploration: dict[str, Any]) -> list[str]:
    if exploration.get("strategy") != "active":
        return ["  exploration: random (Algorithm 1)"]
    return [
        f"  exploration: active, {exploration['rounds']} rounds of {exploration['round']} "
        f"episodes (models of {exploration['rounds_fitted']} stored), pool "
        f"{exploration['pool']}, ReliefF every {exploration['reselect_every']} rounds"
    ]


def render_info(summary: dict[str, Any]) -> str:
    """The summary of :func:`info_command` as text for people."""
    lines = [
        f"{summary['path']}: afford exploration dataset {summary['dataset_id']}",
        f"  sampler {summary['sampler']}, seed {summary['seed']}, created {summary['created']}",
        f"  sensor {summary.get('sensor', 'kurt3d')}, image "
        + " x ".join(str(n) for n in summary.get("image_shape", (360, 360))),
        f"  episodes: {summary['done']}/{summary['episodes']} done"
        + ("" if summary["complete"] else " (incomplete: continue with --resume)"),
        f"  size on disk: {summary['size_bytes'] / 1e6:.1f} MB",
        *_exploration_lines(summary.get("exploration", {"strategy": "random"})),
        "  class balance:",
        *["  " + line for line in _balance_lines(summary["class_balance"])],
    ]
    if "integrity" in summary:
        checked = summary["integrity"]
        lines.append(
            f"  integrity: {checked['chunks_read']} chunks read, "
            + (
                "every checksum matches"
                if checked["checksummed"]
                else "all decode; not checkable: no checksums (written by afford 0.2.0)"
            )
        )
    if "png" in summary:
        lines.append(f"  picture: {summary['png']}")
    return "\n".join(lines)


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford explore`` and ``afford info`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command()
    def info(
        path: Annotated[str, typer.Argument(help="An exploration dataset directory.")],
        png: Annotated[
            str | None, typer.Option(help="Save a few range images with outcomes.")
        ] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace an existing --png.")] = False,
        verify: Annotated[
            bool, typer.Option(help="Read every chunk and check its checksum first.")
        ] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Summarise an exploration dataset: episodes, class balance, a picture."""
        result = info_command(path, png=png, overwrite=overwrite, verify=verify)
        emit(result, as_json, lambda r: print(render_info(r)))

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
            typer.Option(
                help="Active: candidate scenes scanned per round (default: 1.5 x --round)."
            ),
        ] = None,
        reselect_every: Annotated[
            int | None,
            typer.Option(
                help="Active: rounds between ReliefF's feature re-selections (default: 4)."
            ),
        ] = None,
        first_round_from: Annotated[
            str | None,
            typer.Option(
                help="Active: copy the first round from this random run of the same sampler, "
                "seed and configs instead of exploring it again (the same dataset)."
            ),
        ] = None,
        as_json: JsonFlag = False,
    ) -> None:
        """Explore (Algorithm 1): run episodes, store the interaction repository (docs/dataset.md).

        With --sensor, the scans are that sensor's and the features are laid over its image.
        With --strategy active, each round after the first spends its episodes on the most
        uncertain of a pool of scanned scenes (docs/exploration.md).
        """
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
                    first_round_from=first_round_from,
                )
        except ExplorationInterrupted as stop:
            console.print(literal(str(stop)), soft_wrap=True)
            raise
        emit(result, as_json, lambda r: print(render_explore(r)))
