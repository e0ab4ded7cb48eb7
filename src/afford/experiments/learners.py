"""``learners`` (beyond the paper): the paper's learner beside stronger ones, on the same folds.

On the 5.1 clutter data (the ``clutter`` experiment's cached dataset), per behaviour and on one
set of stratified folds (:func:`afford.learning.search.stratified_folds`, seeded from the run's
seed: at seed 0 the folds and the paper learner's scores are the ``clutter`` experiment's):

* ``paper``: min-max scaling, ReliefF's top n, a linear SVM (:func:`behaviour_pipeline` with the
  ``clutter`` experiment's ``n_relevant`` and ``C``);
* ``linear-all``: min-max scaling and the same linear SVM on all 3900 features;
* ``rbf-relieff``: the paper's pipeline with an RBF SVM (``C`` fixed, ``gamma="scale"``);
* ``hgb-all``: scikit-learn's ``HistGradientBoostingClassifier`` on all features (no scaling:
  trees do not need it; early stopping on a tenth of the training part);
* ``mlp-all``: ``StandardScaler`` and an ``MLPClassifier`` with one hidden layer (early stopping
  on a tenth of the training part).

Every learner is a scikit-learn estimator refitted on each fold's training part only (ReliefF
included: no leakage). Reported per learner and behaviour: accuracy and balanced accuracy (fold
means), the wall time of a fit on a training part, and the time to predict one image (its
3900 features to an answer; per image the seven answers summed), all on one thread
(``threadpoolctl`` for BLAS and OpenMP, numba's own threads for ReliefF) so that no learner
gets the shared machine's second core and the others not. Hyper-parameters are fixed, not
searched (written in ``SIZES`` and the report). The out-of-fold predictions and the fold of
every episode are in ``results.json``, so every score can be recomputed from the dataset.
"""

from __future__ import annotations

import contextlib
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments import clutter
from afford.experiments.config import LearnedConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import ACCURACY
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import NonNegativeFloat, PositiveFloat, PositiveInt, frozen

__all__ = [
    "LEARNERS",
    "SIZES",
    "LearnersConfig",
    "behaviour_splits",
    "evaluate_behaviour",
    "learner_summary",
    "make_learner",
    "run",
    "single_thread",
    "verdict",
]

#: The learners, in the report's order, with their labels.
LEARNERS: dict[str, str] = {
    "paper": "ReliefF top n + linear SVM (the paper's)",
    "linear-all": "linear SVM, all 3900 features",
    "rbf-relieff": "RBF SVM on ReliefF's top n",
    "hgb-all": "HistGradientBoosting, all features",
    "mlp-all": "MLP (one hidden layer), all features",
}


@frozen
class LearnersConfig(LearnedConfig):
    """The ``clutter`` experiment's dataset, n, C and folds (:class:`LearnedConfig`; its
    dataset is shared through the cache), then the other learners' fixed hyper-parameters and
    how many images the prediction is timed on.

    Attributes
    ----------
    rbf_C : float
        The RBF SVM's cost.
    hgb_max_iter : int
        The boosting's trees.
    hgb_learning_rate : float
        Its learning rate.
    mlp_hidden : int
        The network's hidden units.
    mlp_alpha : float
        Its L2 penalty.
    mlp_batch : int
        Its minibatch.
    mlp_max_iter : int
        Its epochs.
    timing_images : int
        Images the prediction is timed on.
    timing_repeats : int
        How often.
    """

    rbf_C: PositiveFloat
    hgb_max_iter: PositiveInt
    hgb_learning_rate: PositiveFloat
    mlp_hidden: PositiveInt
    mlp_alpha: NonNegativeFloat
    mlp_batch: PositiveInt
    mlp_max_iter: PositiveInt
    timing_images: PositiveInt
    timing_repeats: PositiveInt


#: The config per scale. Quick scale cuts the boosting and the network to 10 trees and 10
#: epochs (a check that everything runs and is scored right, about a minute and a half of one
#: core); the comparison is at paper scale.
SIZES: dict[str, LearnersConfig] = {
    scale: LearnersConfig(
        episodes=sizes.episodes,
        n_relevant=sizes.n_relevant,
        C=sizes.C,
        cv=sizes.cv,
        rbf_C=10.0,
        hgb_max_iter=hgb,
        hgb_learning_rate=0.1,
        mlp_hidden=256,
        mlp_alpha=1e-4,
        mlp_batch=32,
        mlp_max_iter=mlp,
        timing_images=images,
        timing_repeats=3,
    )
    for (scale, sizes), hgb, mlp, images in zip(
        clutter.SIZES.items(), (10, 200), (10, 200), (20, 100), strict=True
    )
}


#: The scores of a behaviour that could not be cross-validated (all None).
EMPTY = ("accuracy", "accuracy_std", "balanced_accuracy", "fit_s", "predict_ms_per_image",
         "baseline")  # fmt: skip


def make_learner(name: str, sizes: Mapping[str, Any], seed: int) -> Any:
    """The unfitted scikit-learn estimator of learner ``name`` (a key of :data:`LEARNERS`).

    Parameters
    ----------
    sizes : mapping
        ``n_relevant``, ``C`` (the paper learner's and the linear SVM's), ``rbf_C``,
        ``hgb_max_iter``, ``hgb_learning_rate``, ``mlp_hidden``, ``mlp_alpha``,
        ``mlp_batch``, ``mlp_max_iter`` (see :data:`SIZES`).
    seed : int
        ReliefF's draws, the boosting's and the network's initialisation.
    """
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.neural_network import MLPClassifier
    from sklearn.pipeline import Pipeline
    from sklearn.preprocessing import MinMaxScaler, StandardScaler
    from sklearn.svm import SVC

    from afford.learning import LearningConfig
    from afford.learning.config import make_svm
    from afford.learning.pipeline import behaviour_pipeline

    config = LearningConfig(
        n_relevant=int(sizes["n_relevant"]), C=float(sizes["C"]), random_state=int(seed)
    )
    if name == "paper":
        return behaviour_pipeline(config)
    if name == "linear-all":
        return Pipeline([("scale", MinMaxScaler()), ("svm", make_svm(config))])
    if name == "rbf-relieff":
        rbf = SVC(kernel="rbf", C=float(sizes["rbf_C"]), gamma="scale", cache_size=500)
        return behaviour_pipeline(config).set_params(svm=rbf)
    if name == "hgb-all":
        return HistGradientBoostingClassifier(
            max_iter=int(sizes["hgb_max_iter"]),
            learning_rate=float(sizes["hgb_learning_rate"]),
            # A tenth of the training part held out, stopping after 10 rounds without a
            # better loss there: on 800 x 3900 (go-forward, one split) it stopped after 37
            # trees at 86.5 % held-out accuracy where 100 trees without stopping gave 85.0 %
            # in several times the time (~2 s of binning, then ~0.4 s a tree, one core).
            early_stopping=True,
            random_state=int(seed),
        )
    if name == "mlp-all":
        mlp = MLPClassifier(
            hidden_layer_sizes=(int(sizes["mlp_hidden"]),),
            alpha=float(sizes["mlp_alpha"]),
            max_iter=int(sizes["mlp_max_iter"]),
            # Small batches: with scikit-learn's 200 a quick-scale epoch is one Adam step, and
            # early stopping ends the training before it has learned anything.
            batch_size=int(sizes["mlp_batch"]),
            early_stopping=True,
            random_state=int(seed),
        )
        return Pipeline([("scale", StandardScaler()), ("mlp", mlp)])
    raise KeyError(name)


@contextlib.contextmanager
def single_thread() -> Iterator[None]:
    """BLAS, OpenMP (the boosting) and numba (ReliefF) on one thread inside the block."""
    import numba
    from threadpoolctl import threadpool_limits

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        numba.set_num_threads(before)


def evaluate_behaviour(
    X: np.ndarray,
    y: np.ndarray,
    splits: Sequence[tuple[np.ndarray, np.ndarray]],
    factories: Mapping[str, Callable[[], Any]],
    *,
    timing_rows: Sequence[int] = (),
    repeats: int = 3,
) -> dict[str, Any]:
    """Every learner on the same folds of one behaviour, fitted and timed on one thread.

    Parameters
    ----------
    X : (N, F) float64, the features; y : (N,) int 0/1, the behaviour's outcomes
    splits : sequence of (train, test) index arrays
        The folds; every learner sees the same.
    factories : mapping of name -> callable
        Each returns a fresh unfitted estimator.
    timing_rows : sequence of int
        Episodes whose prediction (one row at a time) is timed, on each learner's model of the
        first fold, the learners interleaved image by image.
    repeats : int
        Calls per image and learner; the fastest counts (the others met the shared machine's
        other work).

    Returns
    -------
    dict
        ``fold_baseline``: (folds,) accuracy of the training part's majority outcome;
        ``learners``: per name ``fold_accuracy``, ``fold_balanced_accuracy``, ``fit_s``
        (seconds per fold), ``predicted`` ((N,) out-of-fold 0/1 predictions, a string of
        ``"0"``/``"1"``), ``predict_s`` (seconds per timed image, the fastest of ``repeats``).
    """
    from sklearn.exceptions import ConvergenceWarning

    from afford.learning.search import balanced_accuracy

    y = np.asarray(y, dtype=np.int64)
    predicted = {name: np.full(y.size, -1, np.int64) for name in factories}
    out: dict[str, dict[str, list[float]]] = {
        name: {"fold_accuracy": [], "fold_balanced_accuracy": [], "fit_s": []} for name in factories
    }
    first: dict[str, Any] = {}
    baseline = []
    with single_thread(), warnings.catch_warnings():
        # The network's short quick-scale runs stop at max_iter; that is the setting.
        warnings.simplefilter("ignore", ConvergenceWarning)
        for f, (train, test) in enumerate(splits):
            majority = int(np.bincount(y[train], minlength=2).argmax())
            baseline.append(float(np.mean(y[test] == majority)))
            for name, factory in factories.items():
                estimator = factory()
                start = time.perf_counter()
                estimator.fit(X[train], y[train])
                out[name]["fit_s"].append(time.perf_counter() - start)
                guess = np.asarray(estimator.predict(X[test])).astype(np.int64)
                predicted[name][test] = guess
                out[name]["fold_accuracy"].append(float(np.mean(guess == y[test])))
                out[name]["fold_balanced_accuracy"].append(balanced_accuracy(y[test], guess))
                if f == 0:
                    first[name] = estimator
        timing = {name: [] for name in factories}
        for name in factories:
            first[name].predict(X[:1])  # warm-up: first-call costs are not per image
        for i in timing_rows:
            row = X[i : i + 1]
            for name, model in first.items():
                best = np.inf
                for _ in range(repeats):
                    start = time.perf_counter()
                    model.predict(row)
                    best = min(best, time.perf_counter() - start)
                timing[name].append(best)
    learners = {
        name: {
            **out[name],
            "predicted": "".join(map(str, predicted[name].tolist())),
            "predict_s": timing[name],
        }
        for name in factories
    }
    return {"fold_baseline": baseline, "learners": learners}


def learner_summary(rows: Sequence[Mapping[str, Any]], name: str) -> dict[str, Any]:
    """One learner's means over the scored behaviours, and its cost for all of them.

    ``fit_s``: the seven behaviours' fits on one training part, summed (seconds);
    ``predict_ms_per_image``: median over the timed images of the answers' times summed (one
    image to all answers, milliseconds).
    """
    mine = [r for r in rows if r["learner"] == name and r["accuracy"] is not None]
    if not mine:
        keys = ("accuracy", "balanced_accuracy", "fit_s", "predict_ms_per_image")
        return {"learner": name, "label": LEARNERS.get(name, name), **dict.fromkeys(keys)}
    per_image = np.sum([r["predict_s"] for r in mine], axis=0)
    return {
        "learner": name,
        "label": LEARNERS.get(name, name),
        "accuracy": float(np.mean([r["accuracy"] for r in mine])),
        "balanced_accuracy": float(np.mean([r["balanced_accuracy"] for r in mine])),
        "fit_s": float(np.sum([r["fit_s"] for r in mine])),
        "predict_ms_per_image": float(1e3 * np.median(per_image)) if per_image.size else None,
        "behaviours": len(mine),
    }


#: "At about the paper learner's cost": a fit time at most this many times its own.
CHEAP = 2.0


def verdict(
    summary: Sequence[Mapping[str, Any]], rows: Sequence[Mapping[str, Any]]
) -> dict[str, Any]:
    """Which learner has the best mean accuracy, by how much over the paper's, at what cost.

    Returns
    -------
    dict
        ``winner``, ``winner_balanced`` (best mean balanced accuracy), ``gain`` (winner's mean
        accuracy minus the paper learner's, a fraction), ``balanced_gain``, ``fit_ratio`` and
        ``predict_ratio`` (winner's cost over the paper learner's), ``behaviours_won`` (the
        behaviours where the winner's accuracy beats the paper learner's) and
        ``behaviours_scored``; ``cheap`` and ``cheap_gain``: the most accurate learner that fits
        in at most ``cheap_limit`` (:data:`CHEAP`) times the paper learner's time, and its gain.
    """
    scored = [s for s in summary if s["accuracy"] is not None]
    if not scored:
        return {"winner": None}
    paper = next(s for s in scored if s["learner"] == "paper")
    best = max(scored, key=lambda s: (s["accuracy"], -s["fit_s"]))
    best_bal = max(scored, key=lambda s: (s["balanced_accuracy"], -s["fit_s"]))
    acc = {(r["learner"], r["behaviour"]): r["accuracy"] for r in rows}
    names = [r["behaviour"] for r in rows if r["learner"] == "paper" and r["accuracy"] is not None]
    won = sum(acc[(best["learner"], b)] > acc[("paper", b)] for b in names)
    affordable = [s for s in scored if s["fit_s"] <= CHEAP * paper["fit_s"]]
    cheap = max(affordable, key=lambda s: (s["accuracy"], -s["fit_s"]))

    def ratio(key: str) -> float | None:
        a, b = best[key], paper[key]
        return None if a is None or not b else float(a / b)

    return {
        "winner": best["learner"],
        "winner_balanced": best_bal["learner"],
        "gain": float(best["accuracy"] - paper["accuracy"]),
        "balanced_gain": float(best_bal["balanced_accuracy"] - paper["balanced_accuracy"]),
        "fit_ratio": ratio("fit_s"),
        "predict_ratio": ratio("predict_ms_per_image"),
        "behaviours_won": int(won),
        "behaviours_scored": len(names),
        "cheap": cheap["learner"],
        "cheap_limit": CHEAP,
        "cheap_gain": float(cheap["accuracy"] - paper["accuracy"]),
    }


def behaviour_splits(
    y: np.ndarray, cv: int, seed: int
) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """The stratified folds of one behaviour's outcomes ``y`` ((N,) 0/1), or None when there is
    nothing to cross-validate (one outcome, or a single example of the other)."""
    from afford.learning.search import stratified_folds

    if np.bincount(y, minlength=2).min() < 2:
        return None
    return list(stratified_folds(y, cv, seed).split(np.zeros((y.size, 1)), y))


def _load(path: str) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The done episodes' features (N, 3900) float64, outcomes (N, 7) and behaviour names."""
    from afford.io.datasets import open_dataset
    from afford.learning.evaluation import outcome_matrix

    data = open_dataset(path)
    X = np.asarray(data.features[data.done], dtype=np.float64)
    Y = outcome_matrix(data.outcomes[data.done], X.shape[0])
    return X, Y, list(data.attrs["behaviour_names"])


def _behaviour_scores(task: tuple[str, int, dict[str, Any], int, int]) -> dict[str, Any]:
    """:func:`evaluate_behaviour` of behaviour ``task[1]`` on the dataset at ``task[0]``, in a
    worker process of its own or in this one (it loads the features itself: nothing large is
    pickled to a worker)."""
    path, b, sizes, seed, n_timed = task
    X, Y, _ = _load(path)
    y = Y[:, b]
    splits = behaviour_splits(y, sizes["cv"], seed)
    assert splits is not None  # the parent sends only behaviours that can be cross-validated
    factories = {name: (lambda name=name: make_learner(name, sizes, seed)) for name in LEARNERS}
    return evaluate_behaviour(
        X, y, splits, factories, timing_rows=range(n_timed), repeats=int(sizes["timing_repeats"])
    )


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Cross-validate the five learners on the same folds, time them, compare them."""

    sizes = ctx.sizes
    dataset = ctx.dataset("clutter", sizes["episodes"])
    X, Y, names = _load(str(dataset))
    n_timed = min(int(sizes["timing_images"]), X.shape[0])
    splits_of = {b: behaviour_splits(Y[:, b], sizes["cv"], ctx.seed) for b in range(len(names))}
    # One job per behaviour that can be cross-validated; each learner still fits on one thread,
    # so its times are those of one core whether the behaviours run in one process or in two.
    scored = [b for b, splits in splits_of.items() if splits is not None]
    jobs = [
        (
            f"learners-behaviour{b}",
            {
                "dataset": dataset.name,
                "behaviour": b,
                "sizes": dict(sizes),
                "learners": list(LEARNERS),
            },  # fmt: skip
            (str(dataset), b, dict(sizes), ctx.seed, n_timed),
        )
        for b in scored
    ]
    message = f"{len(LEARNERS)} learners x {sizes['cv']} folds per behaviour"
    all_scores = dict(zip(scored, ctx.memo_map(_behaviour_scores, jobs, message), strict=True))
    rows: list[dict[str, Any]] = []
    folds: list[dict[str, Any]] = []
    predictions: list[dict[str, Any]] = []
    for b, behaviour in enumerate(names):
        splits = splits_of[b]
        if splits is None:
            for name in LEARNERS:
                rows.append({"learner": name, "behaviour": behaviour} | dict.fromkeys(EMPTY))
            continue
        fold_of = np.zeros(Y.shape[0], np.int64)
        for f, (_, test) in enumerate(splits):
            fold_of[test] = f
        scores = all_scores[b]
        folds.append({"behaviour": behaviour, "fold": "".join(map(str, fold_of.tolist()))})
        baseline = float(np.mean(scores["fold_baseline"]))
        for name, s in scores["learners"].items():
            acc = np.asarray(s["fold_accuracy"])
            rows.append(
                {
                    "learner": name,
                    "behaviour": behaviour,
                    "accuracy": float(acc.mean()),
                    "accuracy_std": float(acc.std()),
                    "balanced_accuracy": float(np.mean(s["fold_balanced_accuracy"])),
                    "fit_s": float(np.mean(s["fit_s"])),
                    "predict_ms_per_image": float(1e3 * np.median(s["predict_s"])),
                    "baseline": baseline,
                    "fold_accuracy": s["fold_accuracy"],
                    "fold_balanced_accuracy": s["fold_balanced_accuracy"],
                    "fold_fit_s": s["fit_s"],
                    "predict_s": s["predict_s"],
                }
            )
            predictions.append({"learner": name, "behaviour": behaviour,
                                "predicted": s["predicted"]})  # fmt: skip
    summary = [learner_summary(rows, name) for name in LEARNERS]
    results = {
        "dataset": dataset.name,
        "episodes": int(X.shape[0]),
        "features": int(X.shape[1]),
        "folds": int(sizes["cv"]),
        "timing_images": n_timed,
        "learners": [{"learner": k, "label": v} for k, v in LEARNERS.items()],
        "rows": rows,
        "summary": summary,
        "verdict": verdict(summary, rows),
        "paper_accuracy": ACCURACY["clutter"],
        "fold_of": folds,
        "predictions": predictions,
    }
    by_name = {s["learner"]: s for s in summary}
    headline = [
        Headline(
            name=f"{name} mean accuracy",
            unit="%",
            ours=by_name[name]["accuracy"],
            paper=ACCURACY["clutter"] if name == "paper" else None,
        )
        for name in LEARNERS
    ] + [
        Headline(
            name=f"{name} mean balanced accuracy", unit="%", ours=by_name[name]["balanced_accuracy"]
        )  # fmt: skip
        for name in LEARNERS
    ]
    return ExperimentOutput(
        results=results,
        headline=headline,
    )


#: The report's figures (:data:`afford.experiments.learners_plot.FIGURES`).
LEARNER_FIGURES = ("learners_accuracy.png", "learners_cost.png")


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the figures into ``folder``, the body returned."""
    from afford.experiments.learners_plot import learners_markdown, save_figures

    figures = save_figures(results, Path(folder))
    return Rendered(markdown=learners_markdown(results, results["sizes"]), figures=figures)
