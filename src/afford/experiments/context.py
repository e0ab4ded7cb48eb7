"""What an experiment runs with: its scale, seed and workers, and the cache it shares with others.

:class:`ExperimentContext` is handed to an experiment's ``run``. Through it the experiment
explores datasets (:meth:`~ExperimentContext.dataset`), learns models
(:meth:`~ExperimentContext.learned`) and runs sweeps (:meth:`~ExperimentContext.sweep`); each is
cached under the data folder, keyed by everything it depends on (sampler, parameters, robot,
episodes, seed, learning settings, afford's and the physics' versions), and reused by every
experiment that asks for the same one. A killed run picks up where it stopped: datasets resume
block by block, models and sweeps are written whole or not at all.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford import versions
from afford._files import atomic_write_bytes, atomic_write_json
from afford.errors import InputError

__all__ = ["SCALES", "ExperimentContext", "Learned", "cache_key"]

#: The experiment scales: ``quick`` (minutes, tested end to end) and ``paper`` (the paper's sizes).
SCALES = ("quick", "paper")


def cache_key(data: Mapping[str, Any]) -> str:
    """A 16-hex-digit digest of ``data`` (JSON, sorted keys): the name of a cached result."""
    from afford.jsondata import json_ready

    text = json.dumps(json_ready(dict(data), where="key"), sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclasses.dataclass(frozen=True, kw_only=True)
class Learned:
    """A model learned from a cached dataset, with its cross-validated scores.

    Attributes
    ----------
    model : AffordanceModel
    provenance : dict
        As recorded in the model file.
    behaviours : list of dict
        Per behaviour: ``name``, ``accuracy``, ``balanced_accuracy``, ``baseline`` (5-fold
        cross-validation on the dataset), ``success_rate``, ``n_features``.
    mean : dict
        Their means.
    path : Path
        The model file.
    """

    model: Any
    provenance: dict[str, Any]
    behaviours: list[dict[str, Any]]
    mean: dict[str, Any]
    path: Path


@dataclasses.dataclass(frozen=True, kw_only=True)
class ExperimentContext:
    """The settings and the shared cache of one experiment's run.

    Parameters
    ----------
    name : str
        The experiment.
    scale : {"quick", "paper"}
    seed : int
        Every dataset, sweep and noise of the run derives from it.
    folder : Path
        The report folder being built: ``run`` writes there any data file its ``render`` reads
        beside ``results.json`` (navigation's drawn runs), ``render`` the figures.
    data_dir : Path
        The shared cache: ``datasets/``, ``models/``, ``sweeps/``.
    sizes : dict
        The experiment's sizes at this scale (recorded in its results).
    workers : int or None
        Processes for exploration and sweeps (default: the cores).
    progress : callable or None
        ``progress(done, total, message)``.

    Attributes
    ----------
    wall_parts_s : dict of str to float
        Wall seconds spent computing what the cache did not hold, per part: ``explore``
        (datasets), ``learn`` (models and their cross-validation), ``sweep`` (hand-made
        scenes) and ``memo`` (the experiment's own memoised jobs); models, sweeps and memos
        found in the cache count nowhere, a dataset found complete the moment its check takes.
    """

    name: str
    scale: str
    seed: int
    folder: Path
    data_dir: Path
    sizes: dict[str, Any]
    workers: int | None = None
    progress: Callable[[int, int, str], None] | None = None
    wall_parts_s: dict[str, float] = dataclasses.field(default_factory=dict, compare=False)
    _timing: list[str] = dataclasses.field(
        default_factory=list, init=False, repr=False, compare=False
    )

    @contextlib.contextmanager
    def timed(self, part: str) -> Iterator[None]:
        """Add the block's wall time to ``part``; a part timed inside another (a memo that
        explores a dataset) keeps its own time, the outer one the rest, so no second counts
        twice."""
        started = time.perf_counter()
        self._timing.append(part)
        try:
            yield
        finally:
            self._timing.pop()
            spent = time.perf_counter() - started
            self.wall_parts_s[part] = self.wall_parts_s.get(part, 0.0) + spent
            if self._timing:
                outer = self._timing[-1]
                self.wall_parts_s[outer] = self.wall_parts_s.get(outer, 0.0) - spent

    # -- progress -------------------------------------------------------------------------------
    @property
    def cores(self) -> int:
        """The processes the run spreads its work over: ``workers``, or the cores this
        process may run on."""
        from afford._system import available_cores

        return available_cores() if self.workers is None else int(self.workers)

    def say(self, done: int, total: int, message: str) -> None:
        """Report progress (no-op without a progress callback)."""
        if self.progress is not None:
            self.progress(done, total, f"{self.name}: {message}")

    def rng(self, label: str) -> np.random.Generator:
        """A generator for the part ``label`` of this run, from the run's seed and the label."""
        from afford.experiments.sweeps import label_digest

        spawn_key = (label_digest(label),)
        return np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=spawn_key))

    # -- datasets -------------------------------------------------------------------------------
    def dataset(
        self,
        sampler: str,
        episodes: int,
        *,
        params: Mapping[str, Any] | None = None,
        robot: Any = None,
        seed: int | None = None,
        active: Mapping[str, Any] | None = None,
    ) -> Path:
        """The cached exploration dataset of ``episodes`` episodes of ``sampler``.

        Explored (or resumed, when an earlier run was stopped) into
        ``data_dir/datasets/<sampler>-<episodes>-s<seed>-<key>.zarr``; ``seed`` defaults to the
        run's, so experiments of one seed share their datasets.

        With ``active`` (the keyword arguments of :func:`afford.data.explore` for
        ``strategy="active"``: ``round_size``, ``pool``, ``reselect_every``, ``scorer``, a
        ``LearningConfig``), the run is active exploration (docs/exploration.md), kept as
        ``<sampler>-active-<episodes>-s<seed>-<key>.zarr`` and keyed by those settings too; a
        random dataset's key is what it always was.
        """
        from afford.config import to_dict
        from afford.data import explore
        from afford.geometry import ScannerSpec
        from afford.perception import FeatureConfig
        from afford.sim.robot import RobotSpec
        from afford.sim.samplers import resolve_params
        from afford.sim.settings import SimConfig

        seed = self.seed if seed is None else seed
        robot = robot if robot is not None else RobotSpec()
        key = {
            "sampler": sampler,
            "params": to_dict(resolve_params(sampler, params)),
            "robot": to_dict(robot),
            "scanner": to_dict(ScannerSpec()),
            "sim": to_dict(SimConfig()),
            "features": to_dict(FeatureConfig()),
            "episodes": int(episodes),
            "seed": int(seed),
            "versions": _result_versions(),
        }
        folder = self.data_dir / "datasets"
        # The random run of the same episodes, as this cache names it: an active run's first
        # round is its first episodes, copied rather than explored again where it is there.
        random_path = folder / f"{sampler}-{episodes}-s{seed}-{cache_key(key)}.zarr"
        strategy: dict[str, Any] = {}
        if active is not None:
            strategy = {"strategy": "active", **active}
            key["exploration"] = {
                k: to_dict(v) if dataclasses.is_dataclass(v) else v for k, v in strategy.items()
            }
        folder.mkdir(parents=True, exist_ok=True)
        kind = f"{sampler}-active" if active is not None else sampler
        path = folder / f"{kind}-{episodes}-s{seed}-{cache_key(key)}.zarr"
        label = f"exploring {episodes} {kind} episodes"

        def bar(done: int, total: int, message: str) -> None:
            self.say(done, total, label)

        with self.timed("explore"):  # a complete dataset: the moment it takes to check it
            explore(
                sampler=sampler,
                episodes=episodes,
                seed=seed,
                out=path,
                params=params,
                robot=robot,
                resume=True,
                workers=self.workers,
                progress=bar,
                **strategy,
                **({"first_round_from": random_path} if donor_ready(random_path, active) else {}),
            )
        return path

    # -- models ---------------------------------------------------------------------------------
    def learned(
        self,
        dataset: Path,
        *,
        n_relevant: int = 160,
        C: float = 250.0,
        cv: int = 5,
        false_afforded_cost: float = 1.0,
        boosting: Any = None,
    ) -> Learned:
        """The model learned from ``dataset`` (ReliefF top ``n_relevant``, linear SVM ``C``,
        ``false_afforded_cost``; or, given ``boosting``, a :class:`~afford.learning.BoostingConfig`,
        boosted trees as ``afford learn --learner hgb`` fits them, on one thread), with its
        ``cv``-fold cross-validated scores; cached under ``data_dir/models``."""
        from afford.io.datasets import open_dataset
        from afford.io.models import read_model, save_model
        from afford.jsondata import json_ready
        from afford.learning import LearningConfig, learn
        from afford.validation import to_dict

        if boosting is not None:
            config: Any = boosting
            settings = {"learner": "hgb", **to_dict(boosting)}
            stem_kind, what = "hgb", "boosted trees"
        else:
            config = LearningConfig(
                n_relevant=n_relevant, C=C, false_afforded_cost=false_afforded_cost
            )
            settings = dataclasses.asdict(config)
            if false_afforded_cost == 1.0:
                # Keyed as before the setting existed: models cached then are still found.
                del settings["false_afforded_cost"]
            stem_kind, what = f"n{n_relevant}", f"{n_relevant} features"
        key = cache_key({"dataset": dataset.name, "config": settings, "cv": cv})
        folder = self.data_dir / "models"
        folder.mkdir(parents=True, exist_ok=True)
        stem = f"{dataset.stem}-{stem_kind}-{key}"
        model_path, scores_path = folder / f"{stem}.npz", folder / f"{stem}.json"
        if model_path.exists() and scores_path.exists():
            saved = read_model(model_path)
            model, provenance = saved.model, saved.provenance
            scores = json.loads(scores_path.read_text(encoding="utf-8"))
        else:
            self.say(0, 1, f"learning from {dataset.name} ({what})")
            with self.timed("learn"):
                data = open_dataset(dataset)
                done, attrs = data.done, data.attrs
                result = learn(
                    data.features[done],
                    data.outcomes[done],
                    config=config,
                    cv=cv,
                    names=attrs["behaviour_names"],
                    feature_config=attrs["feature_config"],
                    scanner=attrs["scanner"],
                    robot=attrs["robot"],
                    dataset_id=attrs["dataset_id"],
                    # One OpenMP thread: the trees do not depend on it, and on a shared
                    # machine the threads' spin-waits slow a fit many times over.
                    n_threads=1 if boosting is not None else None,
                    # The trees' fits on the run's workers: the model does not depend on it.
                    n_jobs=self.cores,
                )
                model, provenance = result.model, result.provenance
                save_model(model, model_path, provenance=provenance, overwrite=True)
                scores = {"behaviours": result.behaviours, "mean": result.mean}
                scores = json_ready(scores, where="scores")
                # The scores last: a model file without them is learned again.
                atomic_write_json(scores_path, scores)
            self.say(1, 1, f"learned from {dataset.name}")
        return Learned(
            model=model,
            provenance=provenance,
            behaviours=scores["behaviours"],
            mean=scores["mean"],
            path=model_path,
        )

    # -- sweeps ---------------------------------------------------------------------------------
    def sweep(
        self,
        label: str,
        scenes: list[Any],
        *,
        behaviours: tuple[int, ...] = tuple(range(7)),
        robot: Any = None,
        scan: bool = True,
    ) -> Any:
        """:func:`afford.experiments.sweeps.simulate_scenes` of ``scenes``, cached whole under
        ``data_dir/sweeps`` (keyed by the scenes, behaviours, robot, seed and versions)."""
        from afford.config import to_dict
        from afford.experiments.sweeps import SweepResult, simulate_scenes

        key = cache_key(
            {
                "label": label,
                "scenes": [s.to_dict() for s in scenes],
                "behaviours": list(behaviours),
                "robot": None if robot is None else to_dict(robot),
                "scan": scan,
                "seed": self.seed,
                "versions": _result_versions(),
            }
        )
        folder = self.data_dir / "sweeps"
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{_slug(label)}-s{self.seed}-{key}.npz"
        if path.exists():
            with np.load(path, allow_pickle=False) as stored:
                return SweepResult.from_arrays({k: stored[k] for k in stored.files})
        text = f"{label}: {len(scenes)} scenes"
        with self.timed("sweep"):
            result = simulate_scenes(
                scenes,
                seed=self.seed,
                label=label,
                behaviours=behaviours,
                robot=robot,
                scan=scan,
                workers=self.workers,
                progress=lambda done, total: self.say(done, total, text),
            )
        import io

        buffer = io.BytesIO()
        np.savez(buffer, **result.arrays())
        atomic_write_bytes(path, buffer.getvalue())
        return result

    def memo_path(self, label: str, key: Mapping[str, Any]) -> Path:
        """Where :meth:`memo` keeps the value of ``label`` and ``key`` (it may not exist yet)."""
        digest = cache_key({"key": dict(key), "seed": self.seed, "versions": _result_versions()})
        return self.data_dir / "memo" / f"{_slug(label)}-s{self.seed}-{digest}.json"

    def memo(self, label: str, key: Mapping[str, Any], compute: Callable[[], Any]) -> Any:
        """``compute()`` (JSON data), cached under ``data_dir/memo`` by ``label`` and ``key``."""
        from afford.jsondata import json_ready

        path = self.memo_path(label, key)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists():
            return json.loads(path.read_text(encoding="utf-8"))
        with self.timed("memo"):
            value = json_ready(compute(), where=label)
        atomic_write_json(path, value)
        return value

    def memo_map(
        self,
        compute: Callable[[Any], Any],
        jobs: Sequence[tuple[str, Mapping[str, Any], Any]],
        message: str,
    ) -> list[Any]:
        """``compute(task)`` of every job ``(label, key, task)``, each kept by :meth:`memo` under
        its label and key as it finishes (in any order: a killed run keeps every finished job).

        With more than one worker and more than one job missing, the missing ones run in up to
        ``workers`` spawned processes of one compute thread each; ``compute`` is then pickled by
        name, so it must be a module-level function, and ``task`` should be small (a path, not
        the arrays). Returns the values in the order of ``jobs``.
        """
        from concurrent.futures import as_completed

        values: dict[int, Any] = {}
        todo = []
        for i, (label, key, _task) in enumerate(jobs):
            if self.memo_path(label, key).exists():
                values[i] = self.memo(label, key, dict)  # read back; nothing to compute
            else:
                todo.append(i)
        self.say(len(values), len(jobs), message)
        workers = self.cores
        if workers <= 1 or len(todo) <= 1:
            for i in todo:
                label, key, task = jobs[i]
                values[i] = self.memo(label, key, lambda task=task: compute(task))
                self.say(len(values), len(jobs), message)
        else:
            from afford.data.warm import warm_pool

            with self.timed("memo"), warm_pool(workers) as pool:
                futures = {pool.submit(compute, jobs[i][2]): i for i in todo}
                for future in as_completed(futures):
                    i, value = futures[future], future.result()
                    label, key, _task = jobs[i]
                    values[i] = self.memo(label, key, lambda value=value: value)
                    self.say(len(values), len(jobs), message)
        return [values[i] for i in range(len(jobs))]


def _result_versions() -> dict[str, str]:
    """The versions that change results (afford's and the packages'; not Python's patch)."""
    found = versions()
    return {k: v for k, v in found.items() if k != "python"}


def _slug(label: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in label)[:60]


def check_scale(scale: Any) -> str:
    """``scale`` if it names a scale; else InputError on ``--scale``."""
    if scale not in SCALES:
        raise InputError("--scale", scale, f"must be one of {', '.join(SCALES)}")
    return str(scale)


def donor_ready(path: Path, active: Mapping[str, Any] | None) -> bool:
    """Whether the random run at ``path`` holds an active run's (``active``'s settings) first
    round, to copy (:mod:`afford.data.donor`); False for a random run."""
    if active is None or not path.exists():
        return False
    from afford.data.active import DEFAULT_ROUND
    from afford.data.donor import first_missing
    from afford.io.datasets import open_dataset

    first = int(active.get("round_size") or DEFAULT_ROUND)
    return first_missing(open_dataset(path).done, first) is None
