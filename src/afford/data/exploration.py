"""The exploration phase (paper 4.2, Algorithm 1): fill an interaction repository on disk.

:func:`explore` decides what to run (a new dataset, the unfinished blocks of an interrupted one,
or a replacement), hands the blocks to a backend (:mod:`afford.data.backends`) and returns a
summary. The work of one episode is :func:`afford.data.records.explore_episode`; the run's
configuration :mod:`afford.data.runs`; the writer :mod:`afford.data.store`; the format
:mod:`afford.io.datasets`. It prints nothing: progress goes to a ``progress(done, total,
message)`` callback, and a Ctrl-C comes out as
:class:`~afford.data.interrupts.ExplorationInterrupted`.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from afford.data import active, donor, preflight, selection, store
from afford.data.backends import (
    EpisodeFailed,
    EpisodeFn,
    LocalPool,
    check_reachable,
    local_pool,
    ray_session,
    run_pool,
    run_ray,
    run_serial,
)
from afford.data.interrupts import ExplorationInterrupted, check_ctrl_c, stops_on_every_ctrl_c
from afford.data.records import EpisodeRecord, RunConfig, episode_seed, explore_episode
from afford.data.runs import check_resumable, make_run_config
from afford.errors import InputError
from afford.io.datasets import open_group
from afford.jsondata import json_ready

__all__ = ["BACKENDS", "DEFAULT_BLOCK_SIZE", "Progress", "explore"]

BACKENDS = ("local", "ray")
DEFAULT_BLOCK_SIZE = 16
#: ``progress(done, total, message)``: episodes done of the run's total, after each episode.
Progress = Callable[[int, int, str], None]
#: The message of :data:`Progress` calls.
PROGRESS_MESSAGE = "exploring"


def _names(episode_fn: EpisodeFn) -> tuple[Any, Any]:
    """Behaviour and effect names for the dataset's axes."""
    if episode_fn is explore_episode:
        from afford.behaviours import BEHAVIOUR_NAMES
        from afford.sim.execution import EFFECT_NAMES

        return list(BEHAVIOUR_NAMES), list(EFFECT_NAMES)
    return getattr(episode_fn, "behaviour_names", None), getattr(episode_fn, "effect_names", None)


@stops_on_every_ctrl_c
def explore(
    *,
    sampler: str,
    episodes: int,
    seed: int,
    out: str | os.PathLike,
    workers: int | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    params: Mapping[str, Any] | None = None,
    resume: bool = False,
    overwrite: bool = False,
    block_size: int | None = None,
    robot: Any = None,
    scanner: Any = None,
    sim: Any = None,
    features: Any = None,
    progress: Progress | None = None,
    episode_fn: EpisodeFn | None = None,
    strategy: str = "random",
    round_size: int | None = None,
    pool: int | None = None,
    reselect_every: int | None = None,
    scorer: Any = None,
    first_round_from: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """Run the exploration phase and store the interaction repository at ``out``.

    Episode ``k`` samples a scene from ``(seed, k)`` alone, scans it, computes its features and
    runs the seven behaviours from the same start state (Algorithm 1). With
    ``strategy="active"`` the episodes after the first round are chosen, round by round, among
    a pool of scanned candidate scenes, where the model learned so far is least sure
    (:mod:`afford.data.active`, docs/exploration.md). The dataset written is identical
    whatever the backend, the number of workers and the interruptions.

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
        Parallel workers; default: the cores this process may run on.
    backend : {"local", "ray"}
        A local process pool, or Ray tasks.
    ray_address : str, optional
        A Ray cluster (``"auto"`` or an address); without, a local Ray instance is started.
    params : dict, optional
        Sampler parameters with typed values (``{"max_objects": 3}``); the command line parses
        ``key=value`` strings into this (``afford.commands.data``).
    resume : bool
        Continue the dataset at ``out``, redoing only its unfinished blocks; refused if anything
        it depends on differs. Starts a new dataset when ``out`` does not exist.
    overwrite : bool
        Replace an existing dataset at ``out`` (only ever deletes a verified afford dataset).
    block_size : int, optional
        Episodes per block and chunk (default 16; on resume, the dataset's own).
    robot, scanner, sim, features : dataclass or dict, optional
        ``RobotSpec``, ``ScannerSpec``, ``SimConfig``, ``FeatureConfig``; default configs.
    progress : callable, optional
        ``progress(done, total, message)``: called with the episodes done so far (those of an
        earlier run included) of the run's ``episodes``, once before the first block and then as
        episodes finish.
    episode_fn : callable, optional
        Replaces :func:`explore_episode` (a module-level function, so that it pickles); for
        tests and extensions. Random exploration only.
    strategy : {"random", "active"}
        Algorithm 1 (the default), or active exploration (beyond the paper).
    round_size, pool, reselect_every : int, optional
        Active only: episodes per round (default 256), candidates scanned per round (default
        1.5 x the round: ``afford.data.active.default_pool``), rounds between ReliefF
        re-selections (default 4).
    scorer : LearningConfig, optional
        Active only: the settings of each round's model (the paper's by default).
    first_round_from : path, optional
        Active only: a random run of the same sampler, parameters, seed and configs whose
        first ``round_size`` episodes are copied as the first round (they are that round's
        episodes, to the bit) instead of being explored again (:mod:`afford.data.donor`).
        The dataset is the same with or without it.

    Returns
    -------
    dict
        Summary, plain JSON data: path, dataset_id, sampler, params, seed, episodes, done,
        episodes_run, resumed, backend, workers, success_rate per behaviour (over the done
        episodes), wall_time_s, episodes_per_s, strategy (and for an active run exploration,
        its settings, and rounds; ``first_round_from``, the donor's path or None),
        leftovers (hidden folders beside ``out`` that
        interrupted runs left and afford will not delete: ``{"path", "why"}`` each, to remove
        by hand; see :func:`afford.data.preflight.leftovers`).

    Raises
    ------
    InputError
        Bad arguments; an existing ``out`` without ``resume``/``overwrite``; a refused resume;
        a foreign or corrupt directory.
    ExplorationInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``); the finished blocks are saved.
    EpisodeFailed
        An episode raised; the finished blocks are saved.
    """
    started = time.perf_counter()
    if backend not in BACKENDS:
        raise InputError("--backend", backend, f"must be one of {', '.join(BACKENDS)}")
    if ray_address and backend != "ray":
        raise InputError("--ray-address", ray_address, "needs --backend ray")
    if resume and overwrite:
        raise InputError("--resume", True, "cannot be combined with --overwrite")
    # Before any work (docs/dataset.md, "Limits"): the workers' cap, then the run's limits.
    workers = preflight.plan_workers(workers, backend=backend, address=ray_address)
    real = episode_fn is None
    if not real and strategy == "active":
        raise InputError("episode_fn", episode_fn, "active exploration runs afford's episodes")
    episode_fn = explore_episode if episode_fn is None else episode_fn
    path = Path(out)
    existing = path.exists() or path.is_symlink()
    resuming = existing and resume
    if resuming:
        attrs = dict(open_group(path, mode="r").attrs)
        if block_size is None:
            block_size = attrs["block_size"]
    settings = active.exploration_settings(
        strategy,
        episodes=episodes,
        block_size=block_size,
        round_size=round_size,
        pool=pool,
        reselect_every=reselect_every,
        scorer=scorer,
    )
    if first_round_from is not None and settings is None:
        raise InputError(donor.FLAG, str(first_round_from), "needs --strategy active")
    if settings is not None:
        block_size = settings.block_size
    run = make_run_config(
        sampler=sampler,
        params=params,
        seed=seed,
        episodes=episodes,
        block_size=DEFAULT_BLOCK_SIZE if block_size is None else block_size,
        configs={"robot": robot, "scanner": scanner, "sim": sim, "features": features},
        strict=real,
        exploration=None if settings is None else settings.to_attrs(),
    )
    if resuming and "block_size" in attrs:
        # A stored block size over the limit can never be finished: say so now, not at the end.
        preflight.check_run_limits(
            episodes=run.n_episodes,
            seed=run.seed,
            block_size=attrs["block_size"],
            scanner=run.scanner,
            stored_at=str(path),
        )
    preflight.check_run_limits(
        episodes=run.n_episodes, seed=run.seed, block_size=run.block_size, scanner=run.scanner
    )
    first_round = None
    if first_round_from is not None and settings is not None:
        first = min(settings.round_size, run.n_episodes)
        first_round = donor.CopiedEpisodes(donor.check_donor(first_round_from, run, first))
    if not resuming:
        _check_new_path(path, existing, overwrite)
    preflight.check_out_writable(path, existing=existing, resume=resume)
    preflight.check_backend_available(backend)
    if backend == "ray" and ray_address:
        check_reachable(ray_address)
    # A creation or a deletion (--overwrite) killed midway (kill -9) leaves a hidden folder
    # beside the dataset; clear those of dead processes of this host, and name the others in
    # the summary (preflight.clear_leftovers): afford deletes nothing it cannot tell it wrote.
    leftovers = preflight.clear_leftovers(path)

    probe: dict[int, EpisodeRecord] = {}
    if resuming:
        check_resumable(path, run, attrs)
        resumed = True
    else:
        resumed = False
        # Run episode 0 before touching anything on disk: it gives the arrays' shapes and
        # surfaces a bad sampler parameter as an error while the old dataset is still there.
        record = _probe(episode_fn if first_round is None else first_round, run)
        probe[0] = record
        behaviours, effects = _names(episode_fn)
        layout = store.Layout.from_record(record, behaviour_names=behaviours, effect_names=effects)
        from afford import versions

        attrs = store.make_attrs(run, layout, versions=versions())
        extra = None
        if settings is not None:
            n_behaviours = len(layout.behaviour_names)
            extra = active.active_arrays(settings, run, n_behaviours, layout.n_features)
        if existing:
            store.remove_dataset(path)
        store.create_store(path, run, layout, attrs, extra)

    options = {"backend": backend, "ray_address": ray_address, "workers": workers}
    try:
        summary = _run(
            path,
            run,
            episode_fn,
            probe,
            resumed,
            progress,
            started,
            settings=settings,
            first_round=first_round,
            **options,
        )
    except InputError:
        if not resumed:
            # A start that failed before any block was written (Ray's start-up, say) leaves no
            # empty dataset behind to refuse the same command again.
            _discard_if_empty(path)
        raise
    summary["first_round_from"] = None if first_round is None else first_round.donor
    summary["leftovers"] = leftovers
    return summary


def _run(
    path: Path,
    run: RunConfig,
    episode_fn: EpisodeFn,
    probe: dict[int, EpisodeRecord],
    resumed: bool,
    progress: Progress | None,
    started: float,
    *,
    backend: str,
    ray_address: str | None,
    workers: int,
    settings: active.ActiveSettings | None = None,
    first_round: donor.CopiedEpisodes | None = None,
) -> dict[str, Any]:
    """Run the unfinished blocks of the dataset at ``path`` and return the summary.

    A random run is one stage (every unfinished block); an active one a stage per round
    (:func:`afford.data.selection.stages`), on one pool or Ray session kept across them.
    """
    with store.writer_lock(path):
        if resumed:
            store.remove_partial_writes(path)
        group = open_group(path, mode="r")
        todo = [int(b) for b in np.flatnonzero(~store.block_done(group, run))]
        done = int(np.asarray(group["done"][:]).sum())
        to_run = sum(len(run.block_range(b)) for b in todo)
        widest = len(todo) if settings is None else active.widest_stage(settings, run, todo)
        workers_used = preflight.plan_workers(workers, widest, backend=backend, address=ray_address)
        message = PROGRESS_MESSAGE
        if progress is not None:
            progress(done, run.n_episodes, message)

        def on_episodes(count: int) -> None:
            nonlocal done
            check_ctrl_c()
            done += count
            if progress is not None:
                progress(done, run.n_episodes, message)

        def on_block(block: int, outcomes: Any) -> None:
            check_ctrl_c()

        def note(text: str) -> None:
            check_ctrl_c()
            if progress is not None:
                progress(done, run.n_episodes, f"{PROGRESS_MESSAGE}: {text}")

        stages: Iterable[active.Stage] = (
            [(todo, episode_fn, PROGRESS_MESSAGE)]
            if settings is None
            else selection.stages(path, run, settings, note, first_round)
        )
        try:
            with _session(settings, backend, ray_address, workers_used) as pool:
                for blocks, stage_fn, label in stages:
                    message = f"{PROGRESS_MESSAGE} ({label})" if settings else label
                    if not blocks:
                        continue
                    if isinstance(stage_fn, donor.CopiedEpisodes):
                        # Copies read from disk, here: no physics to spread over workers.
                        run_serial(path, run, blocks, stage_fn, on_episodes, on_block, first=probe)
                    elif backend == "ray":
                        run_ray(
                            path,
                            run,
                            blocks,
                            stage_fn,
                            on_episodes,
                            on_block,
                            workers=workers,
                            address=ray_address,
                        )
                    elif workers_used == 1:
                        run_serial(path, run, blocks, stage_fn, on_episodes, on_block, first=probe)
                    else:
                        run_pool(
                            path,
                            run,
                            blocks,
                            stage_fn,
                            on_episodes,
                            on_block,
                            workers=workers_used,
                            pool=pool,
                        )
                    check_ctrl_c()
        except KeyboardInterrupt as interrupt:
            raise ExplorationInterrupted(str(path)) from interrupt
        return _summary(
            path,
            run,
            group,
            backend=backend,
            workers=workers_used,
            resumed=resumed,
            episodes_run=to_run,
            wall_s=time.perf_counter() - started,
            settings=settings,
        )


@contextlib.contextmanager
def _session(
    settings: active.ActiveSettings | None, backend: str, address: str | None, workers: int
) -> Iterator[LocalPool | None]:
    """What an active run keeps open across its rounds: the local pool or the Ray session
    (a random run, one stage, lets its backend start and stop its own)."""
    if settings is None or (backend != "ray" and workers == 1):
        yield None
    elif backend == "ray":
        with ray_session(workers, address):
            yield None
    else:
        with local_pool(workers) as pool:
            yield pool


def _discard_if_empty(path: Path) -> None:
    """Delete the dataset this call created at ``path`` if none of its episodes is done.

    Left alone if another afford process holds it (its writer lock) or anything fails.
    """
    try:
        done = np.asarray(open_group(path, mode="r")["done"][:])
        if not done.any():
            store.remove_dataset(path)
    except (InputError, OSError, KeyError, ValueError):
        pass


def _check_new_path(path: Path, existing: bool, overwrite: bool) -> None:
    """Refuse a new dataset at ``path`` unless it is free or an afford dataset to replace."""
    store.check_new_dataset_path(path, overwrite=overwrite)


def _probe(episode_fn: EpisodeFn, run: RunConfig) -> EpisodeRecord:
    from afford.data.backends import single_threaded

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
    settings: active.ActiveSettings | None = None,
) -> dict[str, Any]:
    done = np.asarray(group["done"][:], dtype=bool)
    outcomes = np.asarray(group["outcomes"][:])[done]
    names = [str(n) for n in group["behaviour"][:]]
    rates = {
        name: (float(outcomes[:, i].mean()) if len(outcomes) else None)
        for i, name in enumerate(names)
    }
    summary = {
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
        "strategy": "random" if settings is None else "active",
    }
    if settings is not None:
        summary["exploration"] = run.exploration
        summary["rounds"] = active.n_rounds(settings, run.n_episodes)
    return json_ready(summary, where="summary")
