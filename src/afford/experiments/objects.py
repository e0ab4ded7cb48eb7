"""``objects`` (paper 5.4.1, Table 3): go-forward learned on some object types, tested on all.

Single-object episodes (one box, sphere, upright cylinder or lying cylinder at a random
position, size and orientation in front of the robot) come from the ``clutter`` sampler with
exactly one object of one type (:func:`single_object_params`). Per type a pool of training
episodes and a pool of fresh test episodes are run under physics; only go-forward (behaviour 3,
``turn+0``) is simulated, since Table 3 is about it alone. For each of the 15 non-empty subsets
of the four types (the paper's cases, :func:`cases`) a model (ReliefF + linear SVM) is trained
on ``train_episodes`` episodes drawn evenly from the subset's types and tested on every type's
test pool.

The paper's observations are checked by :func:`observations`, one rule each applied to the
paper's table and to ours alike, so that "holds" is computed, never asserted.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.experiments.config import ExperimentConfig, check_below
from afford.experiments.context import ExperimentContext
from afford.experiments.objects_report import (
    SHORT,
    figure,
    lateral_markdown,
    observations_markdown,
    pct,
    table_markdown,
)
from afford.experiments.paper import TABLE3_ACCURACY, TABLE3_TYPES
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import PositiveFloat, PositiveInt, frozen

__all__ = [
    "GO_FORWARD",
    "LATERAL_BANDS_M",
    "SIZES",
    "ObjectsConfig",
    "TYPES",
    "X_RANGE_M",
    "Y_RANGE_M",
    "cases",
    "observations",
    "run",
    "single_object_params",
    "single_object_scenes",
]

#: The four object types in the paper's column order (lying cylinder, box, upright cylinder,
#: sphere; the clutter sampler's names).
TYPES: tuple[str, ...] = TABLE3_TYPES
#: Behaviour index of go-forward (``turn+0``).
GO_FORWARD = 3
#: Where the object's centre is drawn, metres (x ahead, y to the left). "In front": the
#: 0.70 m drive reaches about x = 0.9 m, and |y| <= 0.4 m puts most objects across the path, so
#: that (as in the paper, where case 4 scored 30 % on boxes) most boxes and upright cylinders
#: block; the clutter sampler's 5.1 area (x to 1.6 m, |y| to 0.9 m) left 83 % of single boxes
#: out of the way.
X_RANGE_M = (0.35, 1.0)
Y_RANGE_M = (-0.4, 0.4)
#: Bands of how far aside of the straight path a test object begins (its footprint's smallest
#: |y|, 0 where it lies across the path), metres: the body's half width (0.16 m, wheels
#: included) falls in the third, where touching or passing is a matter of centimetres.
LATERAL_BANDS_M: tuple[tuple[float, float], ...] = (
    (0.0, 0.0),
    (0.0, 0.1),
    (0.1, 0.2),
    (0.2, float("inf")),
)


@frozen
class ObjectsConfig(ExperimentConfig):
    """The single-object scenes, the cases' training sets and their model.

    Attributes
    ----------
    train_per_type : int
        Training episodes per object type.
    test_per_type : int
        Test episodes per object type.
    train_episodes : int
        The training set of one case, drawn evenly from its one to four types (so divisible by
        1, 2, 3 and 4, and at most ``train_per_type``).
    n_relevant : int
        Features the model keeps (ReliefF's top).
    C : float
        The linear SVM's regularisation.
    block : int
        Scenes per cached sweep (a killed run keeps every finished block).
    """

    train_per_type: PositiveInt
    test_per_type: PositiveInt
    train_episodes: PositiveInt
    n_relevant: PositiveInt
    C: PositiveFloat
    block: PositiveInt

    def __post_init__(self) -> None:
        # A case of one type takes all its training episodes from that type's pool.
        check_below(self, "train_episodes", "train_per_type")
        if self.train_episodes % 12:
            raise InputError("train_episodes", self.train_episodes, "must divide by 1, 2, 3 and 4")


#: The config per scale.
SIZES: dict[str, ObjectsConfig] = {
    "quick": ObjectsConfig(
        train_per_type=60,
        test_per_type=40,
        train_episodes=60,
        n_relevant=160,
        C=250.0,
        block=250,
    ),
    "paper": ObjectsConfig(
        train_per_type=1200,
        test_per_type=500,
        train_episodes=1200,
        n_relevant=160,
        C=250.0,
        block=250,
    ),
}


def single_object_params(kind: str) -> dict[str, Any]:
    """The ``clutter`` sampler's parameters for exactly one object of ``kind`` in front."""
    return {
        "min_objects": 1,
        "max_objects": 1,
        "types": [kind],
        "x_range_m": list(X_RANGE_M),
        "y_range_m": list(Y_RANGE_M),
    }


def cases() -> list[tuple[str, ...]]:
    """The 15 non-empty subsets of :data:`TYPES` in the paper's order (case 1 first): single
    types, then pairs, triples and all four, each in column order (the order that fits the
    paper's text: lying cylinders in cases 5, 6, 7, 11, 12, 13 and 15; box + sphere case 9)."""
    return [c for k in range(1, len(TYPES) + 1) for c in itertools.combinations(TYPES, k)]


def single_object_scenes(seed: int, label: str, kind: str, n: int) -> list[Any]:
    """``n`` single-object scenes of ``kind``: scene ``k`` from ``scene_seed(seed, label, k)``;
    a draw that placed no object (every try reached behind the robot) is skipped."""
    from afford.experiments.sweeps import scene_seed
    from afford.sim.samplers import sample_scene

    params = single_object_params(kind)
    scenes: list[Any] = []
    k = 0
    while len(scenes) < n:
        if k > 2 * n + 10:
            raise RuntimeError(f"{kind}: fewer than {n} of {k} draws placed an object")
        scene = sample_scene("clutter", seed=scene_seed(seed, label, k), params=params)
        if len(scene.objects) == 1:
            scenes.append(scene)
        k += 1
    return scenes


def _pool(
    ctx: ExperimentContext, split: str, kind: str, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Features (n, F), go-forward outcomes (n,) and the object's lateral offset (n,), metres,
    of ``n`` scenes of ``kind``, simulated in cached blocks."""
    from afford.sim.samplers.draws import lateral_offset

    label = f"objects-{split}-{kind}"
    scenes = single_object_scenes(ctx.seed, label, kind, n)
    offsets = np.array([lateral_offset(scene.objects[0]) for scene in scenes])
    block = int(ctx.sizes["block"])
    features, success = [], []
    for b, start in enumerate(range(0, n, block)):
        result = ctx.sweep(f"{label}-{b}", scenes[start : start + block], behaviours=(GO_FORWARD,))
        features.append(result.features)
        success.append(result.success[:, GO_FORWARD])
    return np.concatenate(features), np.concatenate(success), offsets


def _fit(features: np.ndarray, success: np.ndarray, sizes: Mapping[str, Any]) -> Any:
    from afford.learning import LearningConfig
    from afford.learning.pipeline import BehaviourClassifier

    config = LearningConfig(n_relevant=int(sizes["n_relevant"]), C=float(sizes["C"]))
    return BehaviourClassifier(config).fit(features, success.astype(np.int8))


def table3(
    ctx: ExperimentContext,
) -> tuple[
    list[dict[str, Any]], list[dict[str, Any]], dict[str, float], dict[str, list[dict[str, Any]]]
]:
    """Train one model per case and test it on every type.

    Returns
    -------
    rows : list of dict
        Per case and test type: ``case``, ``train_types``, ``test_type``, ``accuracy``,
        ``predicted_traversable`` (share of test scenes predicted traversable), ``paper``.
    case_rows : list of dict
        Per case: ``case``, ``train_types``, ``n_train``, ``train_traversable`` (share of its
        training episodes that went forward), ``constant`` (one outcome in training).
    shares : dict
        Per type the traversable share of its test pool.
    lateral : dict
        Per test type, the errors of the case trained on all four types by how far aside of
        the path the object begins (:data:`LATERAL_BANDS_M`; rows of
        :func:`afford.experiments.bands.error_bands`).
    """
    from afford.experiments.bands import error_bands

    sizes = ctx.sizes
    train = {t: _pool(ctx, "train", t, int(sizes["train_per_type"])) for t in TYPES}
    test = {t: _pool(ctx, "test", t, int(sizes["test_per_type"])) for t in TYPES}
    rows, case_rows = [], []
    lateral: dict[str, list[dict[str, Any]]] = {}
    for number, subset in enumerate(cases(), start=1):
        each = int(sizes["train_episodes"]) // len(subset)
        X = np.concatenate([train[t][0][:each] for t in subset])
        y = np.concatenate([train[t][1][:each] for t in subset])
        model = _fit(X, y, sizes)
        case_rows.append(
            {
                "case": number,
                "train_types": list(subset),
                "n_train": int(y.size),
                "train_traversable": float(y.mean()),
                "constant": bool(model.model_.constant),
            }
        )
        for column, kind in enumerate(TYPES):
            predicted = model.predict(test[kind][0]).astype(bool)
            if len(subset) == len(TYPES):
                lateral[kind] = error_bands(
                    test[kind][2], predicted, test[kind][1].astype(bool), LATERAL_BANDS_M
                )
            rows.append(
                {
                    "case": number,
                    "train_types": list(subset),
                    "test_type": kind,
                    "accuracy": float(np.mean(predicted == test[kind][1])),
                    "predicted_traversable": float(predicted.mean()),
                    "paper": TABLE3_ACCURACY[number - 1][column],
                }
            )
        ctx.say(number, 15, f"case {number} of 15")
    shares = {t: float(test[t][1].mean()) for t in TYPES}
    return rows, case_rows, shares, lateral


def _grid(rows: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    """(15, 4) values of ``key`` by case and test type."""
    out = np.full((15, len(TYPES)), np.nan)
    for r in rows:
        out[r["case"] - 1, TYPES.index(r["test_type"])] = r[key]
    return out


def _unseen_mean(grid: np.ndarray, numbers: Sequence[int]) -> float:
    """Mean accuracy over the test types a case did not train on, over cases ``numbers``."""
    subsets = cases()
    values = [
        grid[c - 1, j] for c in numbers for j, t in enumerate(TYPES) if t not in subsets[c - 1]
    ]
    return float(np.mean(values))


def observations(
    grid: np.ndarray, *, all_traversable: Sequence[int] = (4,)
) -> list[dict[str, Any]]:
    """The paper's observations on Table 3, as rules on a (15, 4) accuracy grid (fractions).

    Parameters
    ----------
    grid : (15, 4) array
        Accuracy by case (rows, the paper's order) and test type (:data:`TYPES`).
    all_traversable : sequence of int
        The cases whose training outcomes were all "traversable" (the paper: case 4).

    Returns
    -------
    list of dict
        ``name``, ``rule`` (what is computed), ``values`` (the numbers it compares) and
        ``holds``.
    """
    subsets = cases()
    lying, upright, sphere = (TYPES.index(t) for t in ("lying_cylinder", "cylinder", "sphere"))
    # Case 15 trained on every type: it has no unseen type to count.
    with_lying = [c for c, s in enumerate(subsets, 1) if "lying_cylinder" in s and len(s) < 4]
    without = [c for c, s in enumerate(subsets, 1) if "lying_cylinder" not in s]
    out = []
    # Case 4: trained on traversable objects only, everything is predicted traversable, so the
    # accuracy on a type is its traversable share; the sphere column is then 100 %.
    single = [c for c in all_traversable if len(subsets[c - 1]) == 1]
    out.append(
        {
            "name": "only-traversable",
            "rule": "a case trained on a single type whose outcomes were all traversable "
            "scores 100 % on that type and less on every other (it predicts traversable "
            "everywhere)",
            "values": {str(c): [float(v) for v in grid[c - 1]] for c in single},
            "holds": bool(single)
            and all(
                grid[c - 1, TYPES.index(subsets[c - 1][0])] == 1.0
                and all(
                    grid[c - 1, j] < 1.0 for j in range(len(TYPES)) if TYPES[j] != subsets[c - 1][0]
                )
                for c in single
            ),
        }
    )
    blocking = [2, 3, 8]  # box, upright cylinder, and both: no traversable type in training
    out.append(
        {
            "name": "position-decides",
            "rule": "trained only on boxes and/or upright cylinders (cases 2, 3, 8), most "
            "spheres are predicted not traversable (sphere accuracy < 50 %): position, not "
            "shape, decides",
            "values": {str(c): float(grid[c - 1, sphere]) for c in blocking},
            "holds": all(grid[c - 1, sphere] < 0.5 for c in blocking),
        }
    )
    singles = {c: _unseen_mean(grid, [c]) for c in (1, 2, 3, 4)}
    out.append(
        {
            "name": "lying-alone-generalises",
            "rule": "of the four single-type cases, case 1 (lying cylinders only) has the "
            "highest mean accuracy on the three types it never saw",
            "values": {str(c): v for c, v in singles.items()},
            "holds": max(singles, key=lambda c: singles[c]) == 1,
        }
    )
    carried = {"with": _unseen_mean(grid, with_lying), "without": _unseen_mean(grid, without)}
    out.append(
        {
            "name": "lying-carries",
            "rule": "mean accuracy on unseen types is higher over the cases with lying "
            f"cylinders in training (cases {', '.join(map(str, with_lying))}) than over those "
            f"without ({', '.join(map(str, without))})",
            "values": carried,
            "holds": carried["with"] > carried["without"],
        }
    )
    nine = {
        "case 9": _unseen_mean(grid, [9]),
        "case 2 (box)": float(np.mean(grid[1, [lying, upright]])),
        "case 4 (sphere)": float(np.mean(grid[3, [lying, upright]])),
    }
    out.append(
        {
            "name": "both-outcomes",
            "rule": "case 9 (box and sphere: both outcomes in training) predicts the unseen "
            "lying and upright cylinders better than box alone (case 2) and sphere alone "
            "(case 4) do",
            "values": nine,
            "holds": nine["case 9"] > max(nine["case 2 (box)"], nine["case 4 (sphere)"]),
        }
    )
    return out


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Simulate the single-object pools, train the 15 cases, test them, check the
    observations, report Table 3."""
    from afford.sim.robot import RobotSpec

    rows, case_rows, shares, lateral = table3(ctx)
    half_width = RobotSpec().footprint_m[1] / 2
    ours_grid, paper_grid = _grid(rows, "accuracy"), np.asarray(TABLE3_ACCURACY)
    all_traversable = [r["case"] for r in case_rows if r["train_traversable"] == 1.0]
    ours_obs = observations(ours_grid, all_traversable=all_traversable)
    paper_obs = observations(paper_grid, all_traversable=(4,))
    # Where training held one outcome only, the model is constant: every test scene predicted
    # traversable (checked from the predictions, not assumed).
    everywhere = {
        str(c): min(r["predicted_traversable"] for r in rows if r["case"] == c)
        for c in all_traversable
    }
    differences = np.abs(ours_grid - paper_grid)
    summary = {
        "mean_accuracy": float(ours_grid.mean()),
        "paper_mean_accuracy": float(paper_grid.mean()),
        "mean_abs_difference": float(differences.mean()),
        "max_abs_difference": float(differences.max()),
    }
    headline = [
        Headline(
            name=f"case {r['case']} ({'+'.join(SHORT[t] for t in r['train_types'])}) "
            f"on {SHORT[r['test_type']]}",
            unit="%",
            ours=r["accuracy"],
            paper=r["paper"],
        )
        for r in rows
    ]
    headline += [
        Headline(
            name="mean over Table 3",
            unit="%",
            ours=summary["mean_accuracy"],
            paper=summary["paper_mean_accuracy"],
        ),
        Headline(
            name="mean |ours - paper| over Table 3", unit="%", ours=summary["mean_abs_difference"]
        ),
    ]
    return ExperimentOutput(
        results={
            "types": list(TYPES),
            "x_range_m": list(X_RANGE_M),
            "y_range_m": list(Y_RANGE_M),
            "test_traversable_share": shares,
            "table3": rows,
            "cases": case_rows,
            "all_traversable_cases": all_traversable,
            "all_traversable_min_predicted": everywhere,
            "observations": {"ours": ours_obs, "paper": paper_obs},
            "lateral_errors": lateral,
            "body_half_width_m": half_width,
            "summary": summary,
        },
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the figure into ``folder``, the body returned."""
    sizes, rows, shares = results["sizes"], results["table3"], results["test_traversable_share"]
    everywhere, summary = results["all_traversable_min_predicted"], results["summary"]
    ours_obs, paper_obs = results["observations"]["ours"], results["observations"]["paper"]
    lateral, half_width = results["lateral_errors"], results["body_half_width_m"]
    ours_grid, paper_grid = _grid(rows, "accuracy"), np.asarray(TABLE3_ACCURACY)
    figure(ours_grid, paper_grid, cases(), Path(folder) / "table3.png")
    share_text = ", ".join(f"{SHORT[t]} {pct(shares[t])} %" for t in TYPES)
    n_each = ", ".join(
        f"{n} types: {sizes['train_episodes'] // n} per type" for n in range(1, len(TYPES) + 1)
    )
    constant_text = (
        "Cases whose training episodes all went forward: "
        + ", ".join(
            f"{c} (lowest predicted-traversable share over the test types: {pct(v)} %)"
            for c, v in everywhere.items()
        )
        + "."
        if everywhere
        else "No case's training episodes all went forward."
    )
    body = "\n".join(
        [
            "## Table 3: go-forward accuracy (%) by training types and test type",
            "",
            f"Single-object episodes of the `clutter` sampler (one object, centre uniform in "
            f"x {X_RANGE_M[0]:g}..{X_RANGE_M[1]:g} m, y {Y_RANGE_M[0]:g}..{Y_RANGE_M[1]:g} m, "
            "the `clutter` sampler's sizes, uniform yaw), go-forward simulated in each. Per type "
            f"{sizes['train_per_type']} training and {sizes['test_per_type']} fresh test "
            f"episodes; each case trains on {sizes['train_episodes']} episodes drawn evenly "
            f"from its types ({n_each}), ReliefF top {sizes['n_relevant']} and C = "
            f"{sizes['C']:g}. Traversable share of the test episodes: {share_text}. The "
            "paper's column order is read from its text (its table draws the types).",
            "",
            table_markdown(rows, cases()),
            "",
            f"Mean over the 60 cells: ours {pct(summary['mean_accuracy'])} %, the paper's "
            f"{pct(summary['paper_mean_accuracy'])} %; mean absolute difference "
            f"{pct(summary['mean_abs_difference'])} points (largest "
            f"{pct(summary['max_abs_difference'])}).",
            "",
            "![Table 3](table3.png)",
            "",
            "## The paper's observations",
            "",
            "Each rule is computed on the paper's table and on ours alike.",
            "",
            observations_markdown(ours_obs, paper_obs),
            "",
            constant_text,
            "",
            "## Where the errors lie",
            "",
            "Case 15 (all four types in training) on each test type, by how far aside of the "
            "straight path the object begins (its footprint's smallest |y|; 0: across the path; "
            f"the body's half width is {half_width:.2f} m): errors (false afforded / false "
            "not afforded) of n episodes, and the traversable share there.",
            "",
            lateral_markdown(lateral),
        ]
    )
    return Rendered(markdown=body, figures=["table3.png"])
