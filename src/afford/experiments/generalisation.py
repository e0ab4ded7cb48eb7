"""``generalisation`` (after paper 5.4.2): from simple objects to furniture never seen.

The clutter model (5.1) calls "afforded" much of what its body in fact hits on tables and
chairs (docs/generalisation.md). This experiment measures, on the same held-out furniture
episodes and a held-out clutter set, what each candidate cause is worth:

* the **training scenes**: ``clutter`` (5.1) against ``simple`` (clutter's objects with fixed
  posts, bars, slabs and blocks; :mod:`afford.sim.samplers.simple`) and both together, and
  ``simple`` explored actively (issue 28: after a random first round, each round's episodes the
  scanned candidates the model of the rounds before is least sure of, ``afford explore
  --strategy active``), as many episodes, the recipe's learner scoring them;
* the **amount of data**: the clutter model from a quarter and a half of its episodes;
* the **class balance and decision threshold**: a cost on false "afforded"
  (``LearningConfig.false_afforded_cost``);
* the **feature normalisation**: the min-max scaling fitted on the training scenes, clipped to
  [0, 1] at prediction so that a new scene's features cannot leave the range the SVM saw;
* the **number of features** n;
* a **stronger learner**: gradient-boosted trees on all 3900 features, at a fixed number of
  iterations and, the recipe (:data:`RECIPE`), as ``afford learn --learner hgb`` fits them
  (:class:`~afford.learning.BoostingConfig`'s defaults, early stopping).

Furniture never enters training; tables and chairs are only ever test scenes, explored with
seeds apart from those the recipe was chosen on (the ``furniture`` experiment's). Every label
is what the robot achieved in the physics.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.bands import error_bands
from afford.experiments.clutter import SIZES as CLUTTER_SIZES
from afford.experiments.clutter import ClutterConfig
from afford.experiments.config import Counts, PositiveFloats, check_two_rounds
from afford.experiments.context import ExperimentContext
from afford.experiments.furniture_transfer import FAMILIES, GO_FORWARD
from afford.experiments.generalisation_report import across_seeds
from afford.experiments.paper import FURNITURE
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.learning.config import BoostingConfig
from afford.validation import NonNegativeInt, PositiveInt, frozen, to_dict

__all__ = [
    "ACTIVE",
    "DEPTH_BANDS_M",
    "PAPER_LEARNER",
    "RECIPE",
    "SIZES",
    "GeneralisationConfig",
    "TESTS",
    "across_seeds",
    "clipped_margins",
    "depth_bands",
    "run",
    "scores",
]

#: The test sets: the three furniture families and held-out clutter.
TESTS: tuple[str, ...] = (*FAMILIES, "clutter")

#: The ``simple`` scenes with the paper's learner and settings (ReliefF 320, linear SVM C = 250):
#: the packaged ``general`` model's recipe.
PAPER_LEARNER = "simple"
#: The recommended recipe's variant (docs/generalisation.md): ``simple`` scenes, boosted trees
#: as ``afford learn --learner hgb`` fits them (the packaged ``general-hgb`` model's recipe).
RECIPE = "simple, boosted trees (--learner hgb)"
#: The training set key of the recipe's model (the ``simple`` episodes, learned as trees).
RECIPE_TRAIN = "simple-hgb"
#: The variant trained on the active ``simple`` run (issue 28), and its training set's name.
ACTIVE = "simple, active exploration"
ACTIVE_TRAIN = "simple-active"


@frozen
class GeneralisationConfig(ClutterConfig):
    """The clutter experiment's sizes (``episodes``, ``n_relevant``, ``C``, ``cv``: its dataset
    and model are shared), the ``simple`` dataset, the test sets and the variants.

    Attributes
    ----------
    simple_episodes : int
        Episodes of ``simple`` (as many as clutter's at paper scale; fewer at quick, for the
        test suite's time).
    test_per_family : int
        Test episodes of each furniture family.
    clutter_test : int
        Test episodes of clutter.
    held_out_offset : int
        The test sets are explored at the run's seed plus this (quick: 0, the furniture
        experiment's own sets).
    subsets : tuple of int
        The training subsets' sizes.
    costs : tuple of float
        The false-afforded costs tried.
    features : tuple of int
        The numbers of features tried.
    tree_iterations : int
        The boosted trees' ``max_iter`` (scikit-learn's default 100 at paper scale).
    active_round : int
        Episodes per round of the active ``simple`` run (a pool of two rounds, ReliefF every 4
        rounds: ``afford explore``'s defaults); the run holds at least two rounds.
    """

    simple_episodes: PositiveInt
    test_per_family: PositiveInt
    clutter_test: PositiveInt
    held_out_offset: NonNegativeInt
    subsets: Counts
    costs: PositiveFloats
    features: Counts
    tree_iterations: PositiveInt
    active_round: PositiveInt

    def __post_init__(self) -> None:
        check_two_rounds(self, "active_round", "simple_episodes")


#: The config per scale.
SIZES: dict[str, GeneralisationConfig] = {
    "quick": GeneralisationConfig(
        **dataclasses.asdict(CLUTTER_SIZES["quick"]),
        simple_episodes=100,
        test_per_family=40,
        clutter_test=40,
        held_out_offset=0,
        subsets=(100,),
        costs=(4.0,),
        features=(40,),
        tree_iterations=20,
        active_round=50,
    ),
    "paper": GeneralisationConfig(
        **dataclasses.asdict(CLUTTER_SIZES["paper"]),
        simple_episodes=5000,
        test_per_family=500,
        clutter_test=1000,
        held_out_offset=100,
        subsets=(1250, 2500),
        costs=(2.0, 4.0),
        features=(80, 1000),
        tree_iterations=100,
        active_round=256,
    ),
}


def clipped_margins(model: Any, X: np.ndarray) -> np.ndarray:
    """(n, k) SVM margins of ``model`` (an :class:`~afford.learning.AffordanceModel`) with each
    selected feature's min-max scaling clipped to [0, 1] (the range of the training scenes)."""
    X = np.asarray(X)
    out = np.empty((X.shape[0], len(model.behaviours_)))
    for b, m in enumerate(model.behaviours_):
        if m.constant:
            out[:, b] = m.intercept
            continue
        scaled = X[:, m.selected].astype(np.float64) * m.scale + m.offset
        np.clip(scaled, 0.0, 1.0, out=scaled)
        out[:, b] = scaled @ m.coef + m.intercept
    return out


def scores(predicted: np.ndarray, actual: np.ndarray) -> dict[str, Any]:
    """Go-forward's accuracy, confusion ``[[TN, FP], [FN, TP]]`` and false-afforded rate
    (FP / failures), and the mean accuracy over the behaviours.

    Parameters
    ----------
    predicted, actual : (n, k) bool
    """
    p, a = predicted[:, GO_FORWARD], actual[:, GO_FORWARD]
    tn, fp = int(np.sum(~p & ~a)), int(np.sum(p & ~a))
    fn, tp = int(np.sum(~p & a)), int(np.sum(p & a))
    return {
        "go_forward": float(np.mean(p == a)),
        "mean_of_seven": float(np.mean(predicted == actual)),
        "confusion": [[tn, fp], [fn, tp]],
        "false_afforded_rate": fp / (tn + fp) if tn + fp else None,
        "traversable_share": float(np.mean(a)),
        "n": int(a.shape[0]),
    }


#: Bands of the distance ahead (m) of a test object's nearest footprint corner: nearer than the
#: 0.7 m drive, where the drive ends, beyond it.
DEPTH_BANDS_M: tuple[tuple[float, float], ...] = ((0.0, 0.6), (0.6, 0.9), (0.9, float("inf")))


def depth_bands(
    near_x: np.ndarray, predicted: np.ndarray, actual: np.ndarray
) -> list[dict[str, Any]]:
    """Go-forward's errors by how far ahead the test object begins (:data:`DEPTH_BANDS_M`;
    the rows of :func:`afford.experiments.bands.error_bands`).

    Parameters
    ----------
    near_x : (n,) float
        Metres ahead of the body's centre of each scene's nearest footprint corner.
    predicted, actual : (n,) bool
        Go-forward's prediction and physics outcome.
    """
    return error_bands(near_x, predicted, actual, DEPTH_BANDS_M)


def _near_x(path: Any) -> np.ndarray:
    """(n,) the nearest footprint corner's x of each done episode's first object."""
    from afford.io.datasets import open_dataset
    from afford.sim.samplers.draws import min_x

    data = open_dataset(path)
    return np.array([min_x(data.scene(int(k)).objects[0]) for k in np.flatnonzero(data.done)])


def _arrays(path: Any) -> tuple[np.ndarray, np.ndarray]:
    from afford.io.datasets import open_dataset

    data = open_dataset(path)
    done = data.done
    return np.asarray(data.features[done]), np.asarray(data.outcomes[done]).astype(bool)


def _fit_svm(X: np.ndarray, Y: np.ndarray, config: Any) -> Any:
    from afford.learning import AffordanceModel

    return AffordanceModel(config).fit(X, Y.astype(np.int8))


def _fit_trees(
    X: np.ndarray, Y: np.ndarray, seed: int, iterations: int
) -> Callable[[np.ndarray], np.ndarray]:
    """Gradient-boosted trees per behaviour (scikit-learn's defaults but ``max_iter``, no early
    stopping), on one OpenMP thread: on a shared 2-core machine its threads' spin-waits made
    seven small fits take 291 s instead of 17 s."""
    from sklearn.ensemble import HistGradientBoostingClassifier
    from threadpoolctl import threadpool_limits

    models: list[Any] = []
    with threadpool_limits(1):
        for b in range(Y.shape[1]):
            y = Y[:, b]
            if y.all() or not y.any():
                models.append(bool(y[0]))
                continue
            tree = HistGradientBoostingClassifier(
                max_iter=iterations, early_stopping=False, random_state=seed
            )
            models.append(tree.fit(X, y))

    def predict(features: np.ndarray) -> np.ndarray:
        with threadpool_limits(1):
            columns = [
                np.full(features.shape[0], m) if isinstance(m, bool) else m.predict(features)
                for m in models
            ]
        return np.stack(columns, axis=1).astype(bool)

    return predict


def _variants(sizes: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every variant: its name, the study it belongs to, training set, subset, settings."""
    n, C = int(sizes["n_relevant"]), float(sizes["C"])
    base = {"n_relevant": n, "C": C, "cost": 1.0, "clip": False, "learner": "svm", "subset": None}
    out = [
        {"name": "clutter", "study": "baseline", "train": "clutter", **base},
        {"name": "simple", "study": "training scenes", "train": "simple", **base},
        {"name": "clutter + simple", "study": "training scenes", "train": "both", **base},
        {"name": ACTIVE, "study": "training scenes", "train": ACTIVE_TRAIN, **base},
    ]
    for subset in sizes["subsets"]:
        out.append(
            {
                "name": f"clutter, {subset} episodes",
                "study": "amount of data",
                "train": "clutter",
                **{**base, "subset": int(subset)},
            }
        )
    for train in ("clutter", "simple"):
        for cost in sizes["costs"]:
            out.append(
                {
                    "name": f"{train}, false-afforded cost {cost:g}",
                    "study": "class balance",
                    "train": train,
                    **{**base, "cost": float(cost)},
                }
            )
        out.append(
            {
                "name": f"{train}, clipped scaling",
                "study": "normalisation",
                "train": train,
                **{**base, "clip": True},
            }
        )
    for k in sizes["features"]:
        out.append(
            {
                "name": f"clutter, n = {k}",
                "study": "number of features",
                "train": "clutter",
                **{**base, "n_relevant": int(k)},
            }
        )
    out.append(
        {
            "name": RECIPE,
            "study": "stronger learner",
            "train": "simple",
            **{**base, "learner": "hgb", "n_relevant": None, "C": None},
            "boosting": to_dict(BoostingConfig()),
        }
    )
    if sizes["tree_iterations"]:
        for train in ("clutter", "simple"):
            out.append(
                {
                    "name": f"{train}, gradient-boosted trees",
                    "study": "stronger learner",
                    "train": train,
                    **{
                        **base,
                        "learner": "trees",
                        "n_relevant": None,
                        "C": None,
                        "iterations": int(sizes["tree_iterations"]),
                    },
                }
            )
    return out


def _evaluate(
    variant: Mapping[str, Any],
    train: tuple[np.ndarray, np.ndarray],
    tests: Mapping[str, tuple[np.ndarray, np.ndarray]],
    seed: int,
    cached: Any = None,
) -> dict[str, Any]:
    """The variant's scores on every test set (a model is fit unless ``cached`` is given; an
    ``hgb`` variant's is always given: the context's learned model)."""
    from afford.learning import LearningConfig

    X, Y = train
    if variant["subset"] is not None:
        X, Y = X[: variant["subset"]], Y[: variant["subset"]]
    if variant["learner"] == "hgb" and cached is None:
        raise ValueError(f"variant {variant['name']!r}: its learned model is not given")
    if variant["learner"] == "trees":
        predict = _fit_trees(X, Y, seed, variant["iterations"])
    else:
        model = cached
        if model is None:
            config = LearningConfig(
                n_relevant=variant["n_relevant"],
                C=variant["C"],
                false_afforded_cost=variant["cost"],
            )
            model = _fit_svm(X, Y, config)
        if variant["clip"]:

            def predict(features: np.ndarray, model: Any = model) -> np.ndarray:
                return clipped_margins(model, features) > 0

        else:

            def predict(features: np.ndarray, model: Any = model) -> np.ndarray:
                return np.asarray(model.decision_function(features)) > 0

    result = {name: scores(predict(Xt), Yt) for name, (Xt, Yt) in tests.items()}
    return {"n_train": int(X.shape[0]), "tests": result}


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore (or reuse) the training and test sets, fit every variant, score it."""
    from afford.experiments.sweep_active import active_settings, run_settings

    sizes = ctx.sizes
    episodes = int(sizes["episodes"])
    held_out = ctx.seed + int(sizes["held_out_offset"])
    settings = active_settings(
        int(sizes["active_round"]), n_relevant=sizes["n_relevant"], C=sizes["C"]
    )
    paths = {
        "clutter": ctx.dataset("clutter", episodes),
        "simple": ctx.dataset("simple", int(sizes["simple_episodes"])),
        ACTIVE_TRAIN: ctx.dataset("simple", int(sizes["simple_episodes"]), active=settings),
    }
    test_paths = {
        family: ctx.dataset(
            "furniture", int(sizes["test_per_family"]), params={"types": [family]}, seed=held_out
        )
        for family in FAMILIES
    }
    test_paths["clutter"] = ctx.dataset("clutter", int(sizes["clutter_test"]), seed=held_out + 1)
    tests = {name: _arrays(path) for name, path in test_paths.items()}
    train = {name: _arrays(path) for name, path in paths.items()}
    train["both"] = tuple(
        np.concatenate([train["clutter"][i], train["simple"][i]]) for i in range(2)
    )
    learned = {
        name: ctx.learned(paths[name], n_relevant=sizes["n_relevant"], C=sizes["C"], cv=sizes["cv"])
        for name in ("clutter", "simple")
    }
    # Not cross-validated: its episodes are chosen near the boundary, so their accuracy says
    # nothing about a random scene's; the held-out tests are the comparison.
    learned[ACTIVE_TRAIN] = ctx.learned(
        paths[ACTIVE_TRAIN], n_relevant=sizes["n_relevant"], C=sizes["C"], cv=0
    )
    # The recipe's trees, as `afford learn simple.zarr --learner hgb --cv 0` learns them; the
    # held-out tests, not cross-validation, compare the variants.
    learned[RECIPE_TRAIN] = ctx.learned(paths["simple"], boosting=BoostingConfig(), cv=0)
    rows = []
    variants = _variants(sizes)
    for k, variant in enumerate(variants):
        ctx.say(k, len(variants), f"generalisation: {variant['name']}")
        reuse = (
            variant["train"] in learned
            and variant["learner"] == "svm"
            and variant["subset"] is None
            and variant["cost"] == 1.0
            and variant["n_relevant"] == sizes["n_relevant"]
        )
        key = {
            "variant": variant,
            # The random sets as keyed before the active one existed (memos stay found).
            "train": [paths[name].name for name in ("clutter", "simple")]
            + ([paths[ACTIVE_TRAIN].name] if variant["train"] == ACTIVE_TRAIN else []),
            "tests": {name: p.name for name, p in test_paths.items()},
        }

        def compute(variant: Mapping[str, Any] = variant, reuse: bool = reuse) -> Any:
            cached = learned[variant["train"]].model if reuse else None
            if variant["learner"] == "hgb":
                cached = learned[RECIPE_TRAIN].model
            return _evaluate(variant, train[variant["train"]], tests, ctx.seed, cached)

        rows.append({**variant, **ctx.memo(f"generalisation-{variant['name']}", key, compute)})
    ctx.say(len(variants), len(variants), "generalisation: scored")
    # Keyed by variant name; each variant's model is its training set's.
    bands = {
        name: {
            family: depth_bands(
                _near_x(test_paths[family]),
                np.asarray(learned[trained].model.predict(tests[family][0]))[:, GO_FORWARD] > 0,
                tests[family][1][:, GO_FORWARD],
            )
            for family in FAMILIES
        }
        for name, trained in (
            ("clutter", "clutter"),
            (PAPER_LEARNER, "simple"),
            (RECIPE, RECIPE_TRAIN),
            (ACTIVE, ACTIVE_TRAIN),
        )
    }
    cv = {name: learned[name].mean for name in ("clutter", "simple")}
    recipe = next(r for r in rows if r["name"] == RECIPE)
    paper_learner = next(r for r in rows if r["name"] == PAPER_LEARNER)
    headline = [
        Headline(
            name=f"{name} model, {family.replace('_', ' ')}: go-forward accuracy",
            unit="%",
            ours=r["tests"][family]["go_forward"],
            paper=FURNITURE[family]["accuracy"],
        )
        for name, r in ((RECIPE, recipe), (PAPER_LEARNER, paper_learner))
        for family in FAMILIES
    ]
    headline += [
        Headline(
            name=f"{RECIPE} model, {family.replace('_', ' ')}: mean accuracy of seven",
            unit="%",
            ours=recipe["tests"][family]["mean_of_seven"],
        )
        for family in FAMILIES
    ]
    baseline = next(r for r in rows if r["name"] == "clutter")
    headline += [
        Headline(
            name=f"{name} model, held-out clutter: mean accuracy of seven",
            unit="%",
            ours=r["tests"]["clutter"]["mean_of_seven"],
        )
        for name, r in (("clutter", baseline), (RECIPE, recipe))
    ]
    results = {
        "datasets": {name: p.name for name, p in paths.items()},
        "active": {
            "variant": ACTIVE,
            "dataset": paths[ACTIVE_TRAIN].name,
            "settings": run_settings(settings),
            "scorer": {"n_relevant": int(sizes["n_relevant"]), "C": float(sizes["C"])},
            "go_forward_success_rate": float(train[ACTIVE_TRAIN][1][:, GO_FORWARD].mean()),
            "random_go_forward_success_rate": float(train["simple"][1][:, GO_FORWARD].mean()),
        },
        "tests": {name: p.name for name, p in test_paths.items()},
        "held_out_seed": held_out,
        "recipe": RECIPE,
        "paper_learner": PAPER_LEARNER,
        "cv": cv,
        "rows": rows,
        "depth_bands": bands,
        "paper": {family: FURNITURE[family] for family in FAMILIES},
    }
    return ExperimentOutput(
        results=results,
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the figure into ``folder``, the body returned."""
    from afford.experiments.generalisation_report import body, figure

    rows = results["rows"]
    figure(rows, Path(folder) / "generalisation.png", recipe=results["recipe"])
    markdown = body(
        rows,
        results["sizes"],
        results["cv"],
        seed=results["seed"],
        held_out=results["held_out_seed"],
        recipe=results["recipe"],
        paper_learner=results.get("paper_learner"),
        bands=results["depth_bands"],
        active=results.get("active"),
    )
    return Rendered(markdown=markdown, figures=["generalisation.png"])
