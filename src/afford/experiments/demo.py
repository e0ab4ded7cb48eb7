"""``afford demo``: the whole loop at small scale, with a picture report.

1. explore a few hundred clutter episodes (Algorithm 1) into ``train.zarr``;
2. learn ReliefF + a linear SVM per behaviour (Algorithms 2, 3) with 5-fold cross-validation;
3. explore a fresh held-out run (another seed) and evaluate the model on it;
4. on a few new scenes, predict from the range image alone and compare with what the physics
   then gives;
5. write a report folder: ``README.md`` (Markdown) with pictures of range images, outcomes,
   accuracy per behaviour and where the relevant features look (Figure 8).

The report is rendered from ``results.json`` (the summary, and what the figures need) and the
files it names (:mod:`afford.experiments.demo_report`): :func:`render_folder` rewrites it from
them alone, as an experiment's ``render`` does.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path
from typing import Any

from afford import versions
from afford._files import atomic_save_npy, atomic_write_json, atomic_write_text
from afford.config import to_dict
from afford.errors import InputError
from afford.experiments.demo_report import (
    data_files,
    figure_names,
    render,
    render_folder,
    save_paths,
)
from afford.experiments.report import write_report
from afford.jsondata import json_ready

__all__ = ["MAX_SCENES", "DemoConfig", "render", "render_folder", "run_demo"]

#: New scenes in a report, at most: each is an episode, two pictures and a section of the
#: README.
MAX_SCENES = 100


@dataclasses.dataclass(frozen=True, kw_only=True)
class DemoConfig:
    """What the demo does.

    Parameters
    ----------
    train_episodes : int
        Exploration episodes learned from, 20..``afford.data.preflight.MAX_EPISODES``.
    test_episodes : int
        Held-out episodes (another seed) the model is evaluated on, 1..``MAX_EPISODES``.
    n_scenes : int
        New scenes on which prediction and physics are shown side by side, 0..:data:`MAX_SCENES`.
    seed : int
        The one seed everything is derived from (training run ``seed``, held-out ``seed + 1``,
        new scenes ``seed + 2``), 0..2**64 - 2.
    n_features, C : int, float
        Features per behaviour and SVM cost (the paper's ranges: 100-400, 250-500), as
        :class:`afford.learning.LearningConfig` takes them.
    workers : int or None
        Exploration processes (default: the cores), as ``afford explore --workers`` takes them.
    sampler : str
        Scene sampler.

    Raises
    ------
    InputError
        Any of them out of its range, at construction: :func:`run_demo` gets only a config
        that can run, and so refuses a bad one before it creates anything.
    """

    train_episodes: int = 300
    test_episodes: int = 100
    n_scenes: int = 3
    seed: int = 0
    n_features: int = 160
    C: float = 250.0
    workers: int | None = None
    sampler: str = "clutter"

    def __post_init__(self) -> None:
        # Every argument is checked here, so that a bad one is refused before run_demo creates
        # anything (its hidden build folder included), not by explore or learn inside it.
        from afford.data.preflight import MAX_EPISODES, SEED_BOUND, plan_workers
        from afford.learning import LearningConfig
        from afford.sim.samplers import SAMPLERS

        for name, least, most in (
            ("train_episodes", 20, MAX_EPISODES),
            ("test_episodes", 1, MAX_EPISODES),
            ("n_scenes", 0, MAX_SCENES),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not least <= value <= most:
                raise InputError(
                    f"--{name.replace('_', '-')}", value, f"must be an integer in {least}..{most}"
                )
        # The held-out run explores with seed + 1, and explore's seeds are 64-bit.
        most = SEED_BOUND - 2
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise InputError("--seed", self.seed, f"must be an integer in 0..{most}")
        if not 0 <= self.seed <= most:
            raise InputError(
                "--seed",
                self.seed,
                f"must be an integer in 0..{most} (the held-out run uses seed + 1)",
            )
        plan_workers(self.workers)  # --workers: an integer in 1..4 per core, or None
        if self.sampler not in SAMPLERS:
            raise InputError("sampler", self.sampler, f"must be one of {', '.join(SAMPLERS)}")
        try:
            LearningConfig(n_relevant=self.n_features, C=self.C)
        except InputError as error:
            field = {"n_relevant": "n_features"}.get(error.field, error.field)
            raise InputError(field, error.value, error.reason) from None


_WHAT = "an afford demo report"


def run_demo(
    out: str | os.PathLike,
    *,
    config: DemoConfig | None = None,
    overwrite: bool = False,
    progress: Any = None,
) -> dict[str, Any]:
    """Run the demo and write its report folder ``out``.

    The report is built in a hidden folder beside ``out`` and renamed into place when complete,
    so ``out`` holds either the old report (or nothing) or the whole new one, whatever stops the
    run.

    Parameters
    ----------
    out : path
        Report folder. If it exists it is refused, unless ``overwrite`` and it is a report afford
        wrote and nothing else (:func:`afford.experiments.report.foreign_report`). The datasets
        and the model are written inside it. The report is built beside it and swapped in whole
        (:func:`afford.experiments.report.write_report`).
    config : DemoConfig
    overwrite : bool
        Replace an earlier demo report at ``out``.
    progress : callable, optional
        ``progress(done, total, message)``, called as stages advance (the CLI draws a bar).

    Returns
    -------
    dict
        Summary: cross-validated and held-out scores, the new scenes' predictions and outcomes,
        the files written, wall time and versions.

    Raises
    ------
    InputError
        Bad sizes; ``out`` a link, a file, ``.``, a folder afford did not write, or a report
        without ``overwrite``.
    ReportInterrupted
        On Ctrl-C; its message says what is left at ``out``.
    """
    config = config or DemoConfig()
    out = Path(out)
    return write_report(
        out, lambda work: _build(work, out, config, progress), overwrite=overwrite, what=_WHAT
    )


def _build(work: Path, out: Path, config: DemoConfig, progress: Any) -> dict[str, Any]:
    """Explore, learn, evaluate and draw into the folder ``work``; the report names ``out``."""
    import numpy as np

    from afford.data import explore
    from afford.io.scenes import save_scene
    from afford.learning import predict
    from afford.sim.episode import run_episode
    from afford.sim.samplers import sample_scene

    stages = 5 + config.n_scenes
    say = progress or (lambda done, total, message: None)
    started = time.perf_counter()
    timings: dict[str, float] = {}

    def stage(k: int, message: str) -> None:
        say(k, stages, message)

    t0 = time.perf_counter()
    stage(0, f"exploring {config.train_episodes} training episodes")
    train = explore(
        sampler=config.sampler,
        episodes=config.train_episodes,
        seed=config.seed,
        out=work / "train.zarr",
        workers=config.workers,
    )
    timings["explore_train_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    stage(1, f"exploring {config.test_episodes} held-out episodes")
    heldout = explore(
        sampler=config.sampler,
        episodes=config.test_episodes,
        seed=config.seed + 1,
        out=work / "heldout.zarr",
        workers=config.workers,
    )
    timings["explore_heldout_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    stage(2, "learning (5-fold cross-validation)")
    learned, result = _learn(work / "train.zarr", work / "model.npz", config, shown=out)
    timings["learn_s"] = time.perf_counter() - t0
    stage(3, "evaluating on the held-out run")
    model, provenance = result.model, result.provenance
    evaluated = _evaluate(model, provenance, work / "model.npz", work / "heldout.zarr", shown=out)

    scenes, predictions = [], []
    t0 = time.perf_counter()
    for k in range(config.n_scenes):
        stage(4 + k, f"new scene {k}: predict, then act")
        scene_seed = int(
            np.random.SeedSequence(config.seed + 2, spawn_key=(k,)).generate_state(1, np.uint64)[0]
        )
        scene = sample_scene(config.sampler, seed=scene_seed)
        episode = run_episode(scene, seed=scene_seed)
        stem = f"scene{k:02d}"
        save_scene(scene, work / f"{stem}.json")
        atomic_save_npy(work / f"{stem}_range.npy", episode.range_image)
        predicted = predict(
            model,
            episode.range_image,
            names=provenance["behaviour_names"],
            rotations_deg=provenance["rotation_deg"],
        )
        # The paths for the outcome view, too long for the results: beside them.
        save_paths(work / f"{stem}_paths.npz", [b.trajectory for b in episode.behaviours])
        predictions.append(predicted["behaviours"])
        afforded = [b["afforded"] for b in predicted["behaviours"]]
        actual = [bool(s) for s in episode.success]
        scenes.append(
            {
                "scene": stem,
                "n_objects": len(scene.objects),
                "predicted": afforded,
                "actual": actual,
                "reasons": list(episode.reasons),
                "agree": int(sum(p == a for p, a in zip(afforded, actual, strict=True))),
            }
        )
    timings["new_scenes_s"] = time.perf_counter() - t0
    stage(stages - 1, "writing the report")
    wall = time.perf_counter() - started
    report = {
        "out": str(out),
        "config": to_dict(config),
        "train": _brief(train),
        "heldout": _brief(heldout),
        "learn": learned,
        "evaluate": evaluated,
        "scenes": scenes,
        "timings_s": {k: round(v, 2) for k, v in timings.items()},
        "wall_s": round(wall, 2),
        "versions": versions(),
    }
    stems = [s["scene"] for s in scenes]
    results = {
        **report,
        "figures": figure_names(stems),
        "predictions": predictions,
        # Read by render beside results.json (the demo writes them anyway, or they are long).
        "data_files": data_files(stems),
    }
    results = json_ready(results, where="results")
    atomic_write_json(work / "results.json", results)
    # From the results as results.json holds them, so that a re-render gives the same.
    rendered = render(json.loads(json.dumps(results)), work)
    atomic_write_text(work / "README.md", rendered.markdown)
    atomic_write_json(work / "summary.json", json_ready(report, where="report"))
    stage(stages, "done")
    return report


def _done_episodes(dataset_path: Path) -> tuple[Any, Any, dict[str, Any]]:
    """Features (n, F) and outcomes (n, k) of a dataset's done episodes, and its attributes."""
    from afford.io.datasets import open_dataset

    dataset = open_dataset(dataset_path)
    done = dataset.done
    return dataset.features[done], dataset.outcomes[done], dataset.attrs


def _learn(
    dataset_path: Path, model_path: Path, config: DemoConfig, *, shown: Path
) -> tuple[dict, Any]:
    """Learn from a dataset with 5-fold cross-validation and write the model file.

    Returns the report's ``learn`` part (naming the files as in the folder ``shown``, where the
    report will be) and the :class:`afford.learning.LearnResult`.
    """
    from afford.io.models import save_model
    from afford.learning import LearningConfig, learn

    started = time.perf_counter()
    X, Y, attrs = _done_episodes(dataset_path)
    result = learn(
        X,
        Y,
        config=LearningConfig(n_relevant=config.n_features, C=config.C),
        cv=5,
        names=attrs["behaviour_names"],
        feature_config=attrs["feature_config"],
        scanner=attrs["scanner"],
        robot=attrs["robot"],
        dataset_id=attrs["dataset_id"],
    )
    save_model(result.model, model_path, provenance=result.provenance)
    learned = {
        "model": str(shown / model_path.name),
        "dataset": str(shown / dataset_path.name),
        "dataset_id": attrs["dataset_id"],
        "n_samples": int(X.shape[0]),
        "search": False,
        "cv": 5,
        "behaviours": result.behaviours,
        "mean": result.mean,
        "seconds": round(time.perf_counter() - started, 3),
    }
    return json_ready(learned, where="learn"), result


def _evaluate(
    model: Any, provenance: dict[str, Any], model_path: Path, dataset_path: Path, *, shown: Path
) -> dict[str, Any]:
    """The report's ``evaluate`` part: the model's scores on a held-out dataset (files named as
    in the folder ``shown``)."""
    from afford.learning import evaluate

    X, Y, attrs = _done_episodes(dataset_path)
    scores = evaluate(
        model, X, Y, feature_config=attrs["feature_config"], names=provenance["behaviour_names"]
    )
    training_id = provenance["training"]["dataset_id"]
    evaluated = {
        "model": str(shown / model_path.name),
        "dataset": str(shown / dataset_path.name),
        "dataset_id": attrs["dataset_id"],
        "training_dataset_id": training_id,
        "same_as_training": training_id == attrs["dataset_id"],
        **scores,
    }
    return json_ready(evaluated, where="evaluate")


def _brief(summary: dict[str, Any]) -> dict[str, Any]:
    keep = ("episodes", "done", "success_rate", "wall_time_s", "episodes_per_s", "workers")
    return {k: summary.get(k) for k in keep}
