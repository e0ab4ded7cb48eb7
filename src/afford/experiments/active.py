"""``active`` (beyond the paper, issue 28): learning curves of random and active exploration.

The paper's robot explores at random (Algorithm 1). Active exploration
(:mod:`afford.data.active`, ``afford explore --strategy active``, docs/exploration.md) spends
each round's interactions on the scanned candidate scenes the model learned so far is least
sure of. This experiment asks what that buys: per setup, the held-out accuracy of the paper's
learner (per behaviour ReliefF + a linear SVM) trained on the first ``n`` episodes of each
strategy's run, against ``n``, and how many episodes each strategy needs to reach random
exploration's accuracy at its largest size (the paper's 5000 episodes at paper scale).

The setups are those of the paper's experiments, explored with their samplers: ``clutter``
(5.1), ``ramp`` (``ramps``, 5.2.2), ``gap`` (``gaps``, 5.2.3) and ``boundary`` (the hanging
boxes of ``body-size`` and ``boundary``, 7.2). Per setup and seed:

* the random run is the cached dataset the paper's experiments explore with that sampler and
  seed (episode ``k`` depends on ``(seed, k)`` alone, so its first ``n`` episodes are a random
  run of ``n``);
* the active run is one run of the largest size with the active settings of the config; its
  first ``n`` episodes are what the active robot had interacted with after ``n`` interactions
  (each round is chosen by the model of the rounds before it, never by a later one);
* the held-out set is fresh random episodes of the same sampler at seed ``seed +
  held_out_offset``: a seed stream neither training run draws from (the active run's
  candidates have seeds of their own, :func:`afford.data.active.candidate_seed`).

Every label comes from the physics; every model is fitted on its episodes alone. The report and
figure are :mod:`afford.experiments.active_report`'s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np

from afford.errors import InputError
from afford.experiments.config import Counts, ExperimentConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import Field, NonNegativeInt, PositiveFloat, PositiveInt, frozen

__all__ = [
    "GOAL_FRACTION",
    "SAMPLERS",
    "SIZES",
    "ActiveConfig",
    "across_seeds",
    "active_scans",
    "curve_point",
    "episodes_to_match",
    "render",
    "run",
    "setup_features",
]

#: The setups and the sampler each explores (those of the paper's experiments).
SAMPLERS = {"clutter": "clutter", "ramp": "ramp", "gap": "gap", "boundary": "hanging"}
#: Issue 28's goal: active reaches random's final accuracy in at most this share of its episodes.
GOAL_FRACTION = 1.0 / 3.0
#: Two accuracies closer than this are equal (means of the same held-out counts).
TOLERANCE = 1e-9

Setups = Annotated[tuple[Literal["clutter", "ramp", "gap", "boundary"], ...], Field(min_length=1)]


@frozen
class ActiveConfig(ExperimentConfig):
    """The setups, the curves' sizes, the active runs' settings and the learner.

    Attributes
    ----------
    setups : tuple of str
        Among ``clutter``, ``ramp``, ``gap``, ``boundary`` (:data:`SAMPLERS`), each once.
    curve_episodes : tuple of int
        The training sizes of the curves, ascending; the largest is the size of both runs and
        the one random's target accuracy is read at.
    held_out_episodes : int
        Fresh random episodes per setup the models are scored on.
    held_out_offset : int
        The held-out runs' seed is the run's seed plus this.
    round_size : int
        Active: episodes per round (``--round``); the largest size holds at least two.
    pool : int
        Active: candidates scanned per round (``--pool``), at least ``round_size``.
    reselect_every : int
        Active: rounds between ReliefF's re-selections (``--reselect-every``).
    n_relevant : tuple of int
        Per setup, in the order of ``setups``: the learner's features per behaviour (ReliefF's
        top), for the curves and the active run's scorer alike. At paper scale each setup's
        paper experiment's (``clutter``'s 320; ``ramps``', ``gaps``' and ``boundary``'s active
        side's 160), so both runs are the very datasets those experiments explore (shared by
        key).
    C : float
        The linear SVMs' regularisation, the same for every setup and both strategies.
    """

    setups: Setups
    curve_episodes: Counts
    held_out_episodes: PositiveInt
    held_out_offset: NonNegativeInt
    round_size: PositiveInt
    pool: PositiveInt
    reselect_every: PositiveInt
    n_relevant: tuple[PositiveInt, ...]
    C: PositiveFloat

    def __post_init__(self) -> None:
        if len(set(self.setups)) != len(self.setups):
            raise InputError("setups", list(self.setups), "must name each setup once")
        sizes = list(self.curve_episodes)
        if sizes != sorted(set(sizes)):
            raise InputError("curve_episodes", sizes, "must be strictly ascending")
        if sizes[-1] < 2 * self.round_size:
            raise InputError(
                "curve_episodes",
                sizes,
                f"the largest must hold two rounds of round_size {self.round_size}",
            )
        if len(self.n_relevant) != len(self.setups):
            raise InputError(
                "n_relevant",
                list(self.n_relevant),
                f"must give one per setup ({', '.join(self.setups)})",
            )
        if self.pool < self.round_size:
            raise InputError("pool", self.pool, f"must be at least round_size {self.round_size}")


#: The config per scale. Quick: one setup, two rounds of 16 (a test's end-to-end run); paper:
#: the four setups up to the paper's 5000 episodes in rounds of 256 with a pool of 512 (two
#: rounds, ``EXPERIMENT_POOL_FACTOR``, as the other experiments' active runs; ``afford
#: explore``'s default pool is 384), ReliefF every 4 rounds, and the paper's learner per setup
#: (its paper experiment's features, C = 250); 1666 is a third of 5000, the goal's mark.
SIZES: dict[str, ActiveConfig] = {
    "quick": ActiveConfig(
        setups=("ramp",),
        curve_episodes=(16, 32),
        held_out_episodes=24,
        held_out_offset=300,
        round_size=16,
        pool=32,
        reselect_every=4,
        n_relevant=(160,),
        C=250.0,
    ),
    "paper": ActiveConfig(
        setups=("clutter", "ramp", "gap", "boundary"),
        curve_episodes=(250, 500, 1000, 1666, 2000, 3000, 5000),
        held_out_episodes=1000,
        held_out_offset=300,
        round_size=256,
        pool=512,
        reselect_every=4,
        n_relevant=(320, 160, 160, 160),
        C=250.0,
    ),
}


def curve_point(task: tuple[str, int, str, int, float]) -> dict[str, Any]:
    """The paper's learner on the first ``n`` episodes of a dataset, scored on held-out ones.

    Parameters
    ----------
    task : tuple
        ``(train, n, held_out, n_relevant, C)``: the training dataset's path, how many of its
        first episodes to fit on, the held-out dataset's path, the learner's settings.

    Returns
    -------
    dict
        ``episodes`` (n); the held-out means over the behaviours of ``accuracy``,
        ``balanced_accuracy`` and ``baseline`` (the training majority's); per behaviour
        ``behaviour_accuracy``; ``train_success_rate``, the share of the training trials that
        succeeded (per behaviour, then their mean ``mean_train_success_rate``).
    """
    from afford.io.datasets import open_dataset
    from afford.learning import AffordanceModel, LearningConfig
    from afford.learning.evaluation import evaluate_model

    train, n, held_out, n_relevant, C = task
    data, test = open_dataset(train), open_dataset(held_out)
    if not bool(np.all(data.done[:n])) or not bool(np.all(test.done)):
        raise RuntimeError(f"{train} or {held_out} has unfinished episodes")
    X = np.asarray(data.features[:n], dtype=np.float32)
    Y = np.asarray(data.outcomes[:n]).astype(np.int64)
    model = AffordanceModel(LearningConfig(n_relevant=int(n_relevant), C=float(C))).fit(X, Y)
    scores = evaluate_model(model, np.asarray(test.features), np.asarray(test.outcomes))
    success = Y.mean(axis=0)
    return {
        "episodes": int(n),
        "accuracy": scores["mean"]["accuracy"],
        "balanced_accuracy": scores["mean"]["balanced_accuracy"],
        "baseline": scores["mean"]["baseline"],
        "behaviour_accuracy": [row["accuracy"] for row in scores["behaviours"]],
        "train_success_rate": [float(v) for v in success],
        "mean_train_success_rate": float(success.mean()),
    }


def episodes_to_match(curve: list[dict[str, Any]], target: float) -> int | None:
    """The smallest size of ``curve`` whose accuracy reaches ``target`` (None: none does).

    Only measured points count: no interpolation between them.
    """
    for point in curve:
        if point["accuracy"] is not None and point["accuracy"] >= target - TOLERANCE:
            return int(point["episodes"])
    return None


def setup_features(sizes: dict[str, Any], setup: str) -> int:
    """The learner's features per behaviour for ``setup`` (its entry of ``n_relevant``)."""
    return int(sizes["n_relevant"][list(sizes["setups"]).index(setup)])


def _datasets(ctx: ExperimentContext, setup: str) -> dict[str, Path]:
    """The random, active and held-out datasets of ``setup`` (cached, shared by name)."""
    from afford.learning import LearningConfig

    sizes = ctx.sizes
    sampler, top = SAMPLERS[setup], int(sizes["curve_episodes"][-1])
    active = {
        "round_size": int(sizes["round_size"]),
        "pool": int(sizes["pool"]),
        "reselect_every": int(sizes["reselect_every"]),
        "scorer": LearningConfig(n_relevant=setup_features(sizes, setup), C=float(sizes["C"])),
    }
    return {
        "random": ctx.dataset(sampler, top),
        "active": ctx.dataset(sampler, top, active=active),
        "held_out": ctx.dataset(
            sampler,
            int(sizes["held_out_episodes"]),
            seed=ctx.seed + int(sizes["held_out_offset"]),
        ),
    }


def _held_out_summary(path: Path) -> dict[str, Any]:
    from afford.io.datasets import open_dataset

    data = open_dataset(path)
    success = np.asarray(data.outcomes).astype(np.float64).mean(axis=0)
    return {
        "episodes": int(data.done.sum()),
        "success_rate": [float(v) for v in success],
        "mean_success_rate": float(success.mean()),
    }


def active_scans(episodes: int, round_size: int, pool: int) -> int:
    """Scenes an active run of ``episodes`` scans: round 0's episodes, then each round's pool
    (a shorter last round its share, :func:`afford.data.active.block_candidates`), the kept
    candidates' scans being their episodes'."""
    total = 0
    for start in range(0, episodes, round_size):
        kept = min(round_size, episodes - start)
        if start == 0:
            total += kept
        else:
            total += pool if kept == round_size else -(-pool * kept // round_size)
    return total


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore (or find cached) each setup's three datasets, fit every curve point (memoised,
    in parallel) and read the episodes each strategy needs."""
    from afford.behaviours import BEHAVIOUR_NAMES

    sizes = ctx.sizes
    curve_sizes = [int(n) for n in sizes["curve_episodes"]]
    paths = {setup: _datasets(ctx, setup) for setup in sizes["setups"]}
    jobs = []
    features = {setup: setup_features(sizes, setup) for setup in paths}
    for setup, found in paths.items():
        for strategy in ("random", "active"):
            for n in curve_sizes:
                key = {
                    "train": found[strategy].name,
                    "episodes": n,
                    "held_out": found["held_out"].name,
                    "n_relevant": features[setup],
                    "C": sizes["C"],
                }
                task = (
                    str(found[strategy]),
                    n,
                    str(found["held_out"]),
                    features[setup],
                    sizes["C"],
                )
                jobs.append((f"active-curve-{setup}-{strategy}", key, task))
    points = iter(ctx.memo_map(curve_point, jobs, f"learning curves ({len(jobs)} fits)"))
    rows, matched, headline = [], {}, []
    for setup, found in paths.items():
        curves = {s: [next(points) for _ in curve_sizes] for s in ("random", "active")}
        target = curves["random"][-1]["accuracy"]
        match = {s: episodes_to_match(curves[s], target) for s in curves}
        ratio = None if match["active"] is None else match["active"] / curve_sizes[-1]
        matched[setup] = match
        scans = active_scans(curve_sizes[-1], int(sizes["round_size"]), int(sizes["pool"]))
        rows.append(
            {
                "setup": setup,
                "sampler": SAMPLERS[setup],
                "n_relevant": features[setup],
                "datasets": {k: p.name for k, p in found.items()},
                "held_out": _held_out_summary(found["held_out"]),
                "active_scans": scans,
                "active_scans_per_episode": scans / curve_sizes[-1],
                "curves": curves,
                "target": {"episodes": curve_sizes[-1], "accuracy": target},
                "episodes_to_match": match,
                "active_share": ratio,
                "within_goal": None if ratio is None else ratio <= GOAL_FRACTION + TOLERANCE,
            }
        )
        headline += [
            Headline(name=f"{setup}: random's accuracy at its largest size", unit="%", ours=target),
            Headline(
                name=f"{setup}: active's accuracy at that size",
                unit="%",
                ours=curves["active"][-1]["accuracy"],
            ),
            Headline(
                name=f"{setup}: active's episodes to match it, share of random's",
                unit="%",
                ours=ratio,
            ),
        ]
    return ExperimentOutput(
        results={
            "behaviours": list(BEHAVIOUR_NAMES),
            "goal_fraction": GOAL_FRACTION,
            "setups": rows,
            "episodes_to_match": matched,
        },
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone (:mod:`afford.experiments.active_report`)."""
    from afford.experiments.active_report import render_report

    return render_report(results, Path(folder))


def across_seeds(runs: list[dict[str, Any]]) -> str:
    """Per setup over the seeds: random's final accuracy, active's at the same size, the
    episodes active needs (:mod:`afford.experiments.active_report`)."""
    from afford.experiments.active_report import seeds_markdown

    return seeds_markdown(runs)
