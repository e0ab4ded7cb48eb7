"""The exploration phase (paper 4.2, Algorithm 1): fill an interaction repository on disk.

:func:`explore` decides what to run (a new dataset, the unfinished blocks of an interrupted one,
or a replacement), hands the blocks to a backend (:mod:`afford.data.backends`) and reports. The
work of one episode is :func:`afford.data.episode.explore_episode`; the layout on disk is
:mod:`afford.data.store`.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import signal
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.data import store
from afford.data.backends import EpisodeFn, run_pool, run_ray, run_serial
from afford.data.episode import EpisodeRecord, RunConfig, explore_episode
from afford.errors import InputError

BACKENDS = ("local", "ray")
DEFAULT_BLOCK_SIZE = 16


def parse_param_strings(items: Sequence[str], sampler: str | None = None) -> dict[str, Any]:
    """``["key=value", ...]`` from the command line as a dict.

    With a known ``sampler``, the scene samplers' own parser converts each value by the
    parameter's type (``afford.sim.samplers.parse_params``); otherwise (a custom episode
    function) a value is read as JSON when it parses and kept as a string when not.
    """
    if sampler is not None:
        from afford.sim.samplers import parse_params

        return dict(parse_params(list(items), sampler))
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise InputError("--param", item, "must be key=value")
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text
        out[key.strip()] = value
    return out


def _config_dict(value: Any, default_factory: Any, where: str, strict: bool) -> dict[str, Any]:
    """A config given as None (defaults), a dataclass or a dict, as its full JSON dict."""
    from afford.config import from_dict, to_dict

    if value is None:
        return to_dict(default_factory()())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return to_dict(value)
    if isinstance(value, Mapping):
        if strict:
            # Round trip so that a partial dict and the full one give the same dataset.
            return to_dict(from_dict(default_factory(), dict(value), where=where))
        return dict(value)
    raise InputError(where, value, "must be a config dataclass or a dict")


def _robot_cls() -> type:
    from afford.sim.robot import RobotSpec

    return RobotSpec


def _scanner_cls() -> type:
    from afford.geometry import ScannerSpec

    return ScannerSpec


def _sim_cls() -> type:
    from afford.sim.episode import SimConfig

    return SimConfig


def _feature_cls() -> type:
    from afford.perception import FeatureConfig

    return FeatureConfig


def _names(episode_fn: EpisodeFn) -> tuple[Any, Any]:
    """Behaviour and effect names for the dataset's axes."""
    if episode_fn is explore_episode:
        from afford.behaviours import BEHAVIOUR_NAMES
        from afford.sim.behaviours import EFFECT_NAMES

        return list(BEHAVIOUR_NAMES), list(EFFECT_NAMES)
    return getattr(episode_fn, "behaviour_names", None), getattr(episode_fn, "effect_names", None)


def _check_resumable(path: Path, run: RunConfig, attrs: dict[str, Any]) -> None:
    """Refuse to continue a dataset written with anything different."""
    stored = store.run_config_from_attrs(attrs)
    mine, theirs = run.identity(), stored.identity()
    names = {
        "n_episodes": "number of episodes (--episodes)",
        "seed": "seed (--seed)",
        "sampler": "sampler (--sampler)",
        "params": "sampler parameters (--param)",
        "robot": "robot spec",
        "scanner": "scanner spec",
        "sim": "sim config",
        "feature_config": "feature config",
    }
    for key in mine:
        if mine[key] != theirs[key]:
            detail = ""
            if isinstance(mine[key], dict) and isinstance(theirs[key], dict):
                keys = sorted(set(mine[key]) | set(theirs[key]))
                diff = [k for k in keys if mine[key].get(k) != theirs[key].get(k)]
                detail = (
                    f" ({', '.join(diff[:3])}: {[theirs[key].get(k) for k in diff[:3]]} "
                    f"there, {[mine[key].get(k) for k in diff[:3]]} here)"
                )
            else:
                detail = f" ({theirs[key]!r} there, {mine[key]!r} here)"
            raise InputError(
                "--resume",
                str(path),
                f"refused: the dataset was written with a different {names.get(key, key)}{detail}",
            )
    if run.block_size != stored.block_size:
        raise InputError(
            "--block-size",
            run.block_size,
            f"refused: the dataset at {path} is written in blocks of {stored.block_size}",
        )
    from afford import versions

    here, there = versions(), attrs.get("versions", {})
    for package in ("afford", "mujoco"):
        if there.get(package) != here.get(package):
            raise InputError(
                "--resume",
                str(path),
                f"refused: the dataset was written with "
                f"{package} {there.get(package)}, this is {here.get(package)}; "
                "its episodes would not match",
            )


def _progress_bar(total: int, done: int) -> Any:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.text import Text

    class RateColumn(ProgressColumn):
        def render(self, task: Any) -> Text:
            speed = task.finished_speed or task.speed
            return Text("  -- ep/s" if speed is None else f"{speed:5.1f} ep/s")

    progress = Progress(
        TextColumn("exploring"),
        BarColumn(),
        MofNCompleteColumn(),
        RateColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
    )
    task = progress.add_task("episodes", total=total, completed=done)
    return progress, task


#: Ctrl-Cs seen by :func:`_note_ctrl_c` during the current :func:`explore` call.
_CTRL_C: list[int] = []


def _note_ctrl_c(signum: int, frame: Any) -> None:
    _CTRL_C.append(signum)
    raise KeyboardInterrupt


def _check_ctrl_c() -> None:
    """Raise KeyboardInterrupt again if a Ctrl-C came and its exception got lost."""
    if _CTRL_C:
        raise KeyboardInterrupt


def _stops_on_every_ctrl_c(function: Callable[..., Any]) -> Callable[..., Any]:
    """Run ``function`` with a SIGINT handler that raises as Python's does and remembers.

    Some code drops a KeyboardInterrupt silently when the signal lands in it: Cython's module
    initialisation (numcodecs, imported on zarr's first use inside ``explore``) clears the
    error of its ``collections.abc`` registrations, and weakref callbacks (importlib's module
    locks) only print it. ``explore`` then looks again (:func:`_check_ctrl_c`) at each episode
    and block, so a Ctrl-C always stops the run. Only Python's default handler is replaced:
    SIGINT ignored (a background job of a non-interactive shell) or an application's own
    handler are left as they are.
    """

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if (
            threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
        ):
            return function(*args, **kwargs)
        _CTRL_C.clear()
        signal.signal(signal.SIGINT, _note_ctrl_c)
        try:
            return function(*args, **kwargs)
        finally:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            _CTRL_C.clear()

    return wrapper


@_stops_on_every_ctrl_c
def explore(
    *,
    sampler: str,
    episodes: int,
    seed: int,
    out: str | os.PathLike,
    workers: int | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    params: Mapping[str, Any] | Sequence[str] | None = None,
    resume: bool = False,
    overwrite: bool = False,
    block_size: int | None = None,
    robot: Any = None,
    scanner: Any = None,
    sim: Any = None,
    features: Any = None,
    progress: bool = False,
    episode_fn: EpisodeFn | None = None,
) -> dict[str, Any]:
    """Run the exploration phase and store the interaction repository at ``out``.

    Episode ``k`` samples a scene from ``(seed, k)`` alone, scans it, computes its features and
    runs the seven behaviours from the same start state (Algorithm 1). The dataset written is
    identical whatever the backend, the number of workers and the interruptions.

    Parameters
    ----------
    sampler : str
        Scene sampler (``afford.sim.samplers.SAMPLERS``), e.g. ``"clutter"``.
    episodes : int
        Number of episodes ``m`` (the paper: 5000).
    seed : int
        Global seed, >= 0.
    out : path
        The dataset directory (a zarr v3 store, e.g. ``runs/clutter.zarr``).
    workers : int, optional
        Parallel workers; default ``os.cpu_count()``.
    backend : {"local", "ray"}
        A local process pool, or Ray tasks.
    ray_address : str, optional
        A Ray cluster (``"auto"`` or an address); without, a local Ray instance is started.
    params : dict or list of "key=value", optional
        Sampler parameters.
    resume : bool
        Continue the dataset at ``out``, redoing only its unfinished blocks; refused if anything
        it depends on differs. Starts a new dataset when ``out`` does not exist.
    overwrite : bool
        Replace an existing dataset at ``out`` (only ever deletes a verified afford dataset).
    block_size : int, optional
        Episodes per block and chunk (default 16; on resume, the dataset's own).
    robot, scanner, sim, features : dataclass or dict, optional
        ``RobotSpec``, ``ScannerSpec``, ``SimConfig``, ``FeatureConfig``; default configs.
    progress : bool
        Show a progress bar on stderr.
    episode_fn : callable, optional
        Replaces :func:`explore_episode` (a module-level function, so that it pickles); for
        tests and extensions.

    Returns
    -------
    dict
        Summary: path, dataset_id, episodes, done, episodes_run, success_rate per behaviour,
        wall_time_s, episodes_per_s, backend, workers, resumed.

    Raises
    ------
    InputError
        Bad arguments; an existing ``out`` without ``resume``/``overwrite``; a refused resume;
        a foreign or corrupt directory.
    """
    started = time.perf_counter()
    if backend not in BACKENDS:
        raise InputError("--backend", backend, f"must be one of {', '.join(BACKENDS)}")
    if ray_address and backend != "ray":
        raise InputError("--ray-address", ray_address, "needs --backend ray")
    if resume and overwrite:
        raise InputError("--resume", True, "cannot be combined with --overwrite")
    workers = _cores() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("--workers", workers, "must be an integer >= 1")
    real = episode_fn is None
    episode_fn = explore_episode if episode_fn is None else episode_fn
    if real:
        from afford.sim.samplers import SAMPLERS

        if sampler not in SAMPLERS:
            raise InputError("--sampler", sampler, f"must be one of {', '.join(SAMPLERS)}")
    if params is None:
        params = {}
    elif not isinstance(params, Mapping):
        params = parse_param_strings(list(params), sampler if real else None)
    if real:
        from afford.config import to_dict
        from afford.sim.samplers import resolve_params

        # All of the sampler's parameters, defaults filled in: the same scenes give the same
        # dataset id whether a default was spelled out or not.
        params = to_dict(resolve_params(sampler, params))
    path = Path(out)
    existing = path.exists() or path.is_symlink()
    if existing and resume:
        group = store.check_store(path, mode="r")
        attrs = dict(group.attrs)
        if block_size is None:
            block_size = attrs["block_size"]
    block_size = DEFAULT_BLOCK_SIZE if block_size is None else block_size
    run = RunConfig(
        sampler=sampler,
        params=dict(params),
        seed=seed,
        n_episodes=episodes,
        block_size=block_size,
        robot=_config_dict(robot, _robot_cls, "robot", real),
        scanner=_config_dict(scanner, _scanner_cls, "scanner", real),
        sim=_config_dict(sim, _sim_cls, "sim", real),
        features=_config_dict(features, _feature_cls, "feature_config", real),
    )

    probe: dict[int, EpisodeRecord] = {}
    if existing and resume:
        _check_resumable(path, run, attrs)
        resumed = True
    else:
        resumed = False
        if existing and not overwrite:
            raise InputError(
                "--out",
                str(path),
                "exists; pass --resume to continue it or --overwrite to replace it",
            )
        if existing and not store.is_afford_dataset(path):
            raise InputError(
                "--out",
                str(path),
                "exists and is not an afford dataset; refusing to delete it (remove it yourself)",
            )
        if not path.parent.is_dir():
            raise InputError("--out", str(path), "its folder does not exist")
        # Run episode 0 before touching anything on disk: it gives the arrays' shapes and
        # surfaces a bad sampler parameter as an error while the old dataset is still there.
        record = _probe(episode_fn, run)
        probe[0] = record
        behaviours, effects = _names(episode_fn)
        layout = store.Layout.from_record(record, behaviour_names=behaviours, effect_names=effects)
        from afford import versions

        attrs = store.make_attrs(run, layout, versions=versions())
        if existing:
            store.remove_dataset(path)
        store.create_store(path, run, layout, attrs)

    with store.writer_lock(path):
        if resumed:
            store.remove_partial_writes(path)
        group = store.check_store(path, mode="r")
        todo = [int(b) for b in np.flatnonzero(~store.block_done(group, run))]
        done_before = int(np.asarray(group["done"][:]).sum())
        to_run = sum(len(run.block_range(b)) for b in todo)
        workers_used = max(1, min(workers, len(todo)))
        bar = task = None
        if progress:
            bar, task = _progress_bar(run.n_episodes, done_before)
            bar.start()

        def on_episodes(count: int) -> None:
            _check_ctrl_c()
            if bar is not None:
                bar.advance(task, count)

        def on_block(block: int, outcomes: Any) -> None:
            _check_ctrl_c()

        try:
            if not todo:
                pass
            elif backend == "ray":
                run_ray(
                    path,
                    run,
                    todo,
                    episode_fn,
                    on_episodes,
                    on_block,
                    workers=workers,
                    address=ray_address,
                )
            elif workers_used == 1:
                run_serial(path, run, todo, episode_fn, on_episodes, on_block, first=probe)
            else:
                run_pool(path, run, todo, episode_fn, on_episodes, on_block, workers=workers_used)
            _check_ctrl_c()
        except KeyboardInterrupt:
            if bar is not None:
                bar.stop()
                bar = None
            from rich.console import Console

            Console(stderr=True).print(
                f"interrupted: finished blocks are saved in {path}; continue with --resume"
            )
            raise
        finally:
            if bar is not None:
                bar.stop()
        return _summary(
            path,
            run,
            group,
            backend=backend,
            workers=workers_used,
            resumed=resumed,
            episodes_run=to_run,
            wall_s=time.perf_counter() - started,
        )


def _cores() -> int:
    """The cores this process may run on (its affinity mask, where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _probe(episode_fn: EpisodeFn, run: RunConfig) -> EpisodeRecord:
    from afford.data.backends import EpisodeFailed, single_threaded
    from afford.data.episode import episode_seed

    try:
        with single_threaded():
            return episode_fn(0, run)
    except InputError:
        raise
    except Exception as error:
        raise EpisodeFailed(
            f"episode 0 (episode_seed {episode_seed(run.seed, 0)}) failed: "
            f"{type(error).__name__}: {error}"
        ) from error


def _summary(
    path: Path,
    run: RunConfig,
    group: Any,
    *,
    backend: str,
    workers: int,
    resumed: bool,
    episodes_run: int,
    wall_s: float,
) -> dict[str, Any]:
    done = np.asarray(group["done"][:], dtype=bool)
    outcomes = np.asarray(group["outcomes"][:])[done]
    names = [str(n) for n in group["behaviour"][:]]
    rates = {
        name: (float(outcomes[:, i].mean()) if len(outcomes) else None)
        for i, name in enumerate(names)
    }
    return {
        "path": str(path),
        "dataset_id": group.attrs["dataset_id"],
        "sampler": run.sampler,
        "params": run.params,
        "seed": run.seed,
        "episodes": run.n_episodes,
        "done": int(done.sum()),
        "episodes_run": episodes_run,
        "resumed": resumed,
        "backend": backend,
        "workers": workers,
        "success_rate": rates,
        "wall_time_s": round(wall_s, 3),
        # Over the whole call (probe episode, store creation and start-up included).
        "episodes_per_s": round(episodes_run / wall_s, 3) if wall_s > 0 else None,
    }
