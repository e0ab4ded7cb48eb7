"""``selection`` (paper 7.1 and 7.2, Table 5, Figure 14, Table 6): a wrapper beside ReliefF.

On the 5.1 clutter data (the ``clutter`` experiment's dataset, shared through the cache), for
go-forward (``turn+0``):

* **Table 5.** Sequential forward selection (the paper's MATLAB ``sequentialfs``: start empty,
  add the feature whose addition gives the best 10-fold cross-validated linear-SVM accuracy),
  :class:`afford.learning.wrapper.SequentialForwardSelector`, with each selected feature's
  ReliefF rank (ReliefF on the same data, the paper's m = 1000, k = 10).
* **Figure 14.** Accuracy with the first ``n`` features: sequentialfs for n <= 20 (the
  selector's own cross-validated accuracy after each step) and ReliefF's top n up to 320, both
  10-fold cross-validated on the same folds (the features chosen on all the data, as in the
  paper, so the wrapper's curve carries its selection's optimism).
* **Table 6.** Eight hand-made scenes (:func:`table6_scenes`), go-forward run in the physics
  for the ground truth, against the classifiers Seqfs(1, 2, 3, 4, 20) and ReliefF(1, 2, 3, 4,
  320), each trained on all the data with its first n features: right or wrong per scene.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.config import ExperimentConfig, Folds
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import FIGURE14_ACCURACY, TABLE5_RELIEFF_RANKS, TABLE6_RIGHT
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.sim.scene import Box, Cylinder, Scene, Sphere
from afford.validation import PositiveFloat, PositiveInt, frozen

__all__ = [
    "FORWARD",
    "SIZES",
    "SelectionConfig",
    "TABLE6_N",
    "relieff_ranks",
    "render",
    "run",
    "table6_scenes",
]

#: Go-forward's behaviour index (``turn+0``).
FORWARD = 3
#: The classifiers of Table 6: first n features of each method.
TABLE6_N: dict[str, tuple[int, ...]] = {"seqfs": (1, 2, 3, 4, 20), "relieff": (1, 2, 3, 4, 320)}
#: ReliefF's n on Figure 14.
RELIEFF_CURVE_N: tuple[int, ...] = (1, 2, 3, 4, 5, 10, 20, 40, 80, 160, 320)


@frozen
class SelectionConfig(ExperimentConfig):
    """The wrapper's dataset, steps, candidates and folds.

    Attributes
    ----------
    episodes : int
        Episodes of the ``clutter`` dataset (the same cached one).
    steps : int
        Features the forward selection adds.
    candidates : int
        Features it chooses from (all, or as many evenly spread).
    cv : int
        Cross-validation folds of each step.
    C : float
        The linear SVM's regularisation.
    """

    episodes: PositiveInt
    steps: PositiveInt
    candidates: PositiveInt
    cv: Folds
    C: PositiveFloat


#: The config per scale: the ``clutter`` experiment's episodes, the paper's 20 steps over all
#: 3900 candidates with 10 folds. At quick scale (200 episodes) the full selection takes well
#: under a minute (bench/bench_wrapper.py: its cost grows with the episodes), so nothing is cut.
SIZES: dict[str, SelectionConfig] = {
    "quick": SelectionConfig(episodes=200, steps=20, candidates=3900, cv=10, C=250.0),
    "paper": SelectionConfig(episodes=5000, steps=20, candidates=3900, cv=10, C=250.0),
}


def table6_scenes() -> list[Scene]:
    """The eight exemplary setups of Table 6 (the robot at the origin facing +x).

    1-6 hold one object each (the paper: "the first six setups that included single
    objects"), 7 a near sphere and a farther box (the paper's seventh), 8 a cluttered front.
    Sizes are within the clutter sampler's ranges.
    """
    return [
        Scene(name="1 box ahead", objects=(Box(center=(0.70, 0.0), size=(0.3, 0.3, 0.3)),)),
        Scene(name="2 sphere ahead", objects=(Sphere(center=(0.60, 0.0), radius=0.12),)),
        Scene(
            name="3 upright cylinder ahead",
            objects=(Cylinder(center=(0.70, 0.0), radius=0.12, length=0.4),),
        ),
        Scene(
            name="4 lying cylinder along the path",
            objects=(
                Cylinder(center=(0.75, 0.0), radius=0.08, length=0.5, lying=True, axis_yaw_deg=0),
            ),
        ),
        Scene(
            name="5 lying cylinder across the path",
            objects=(
                Cylinder(center=(0.60, 0.0), radius=0.08, length=0.6, lying=True, axis_yaw_deg=90),
            ),
        ),
        Scene(
            name="6 box beside the path",
            objects=(Box(center=(0.80, 0.75), size=(0.3, 0.3, 0.4)),),
        ),
        Scene(
            name="7 near sphere, farther box",
            objects=(
                Sphere(center=(0.55, 0.0), radius=0.10),
                # Near enough that the pushed sphere is pinned against it within the drive.
                Box(center=(1.15, 0.0), size=(0.3, 0.5, 0.4)),
            ),
        ),
        Scene(
            name="8 clutter",
            objects=(
                Cylinder(center=(0.60, 0.1), radius=0.06, length=0.5, lying=True, axis_yaw_deg=80),
                Sphere(center=(0.95, -0.25), radius=0.15),
                Box(center=(1.10, 0.45), size=(0.25, 0.25, 0.5)),
                Cylinder(center=(0.55, -0.65), radius=0.10, length=0.5),
                Box(center=(1.45, -0.05), size=(0.2, 0.3, 0.3)),
            ),
        ),
    ]


def ties_from(scores: list[float]) -> int | None:
    """The first step from which no step raised the accuracy any more (None if the last did):
    from there every candidate ties at best, and the lowest feature index is taken."""
    first = None
    for k in range(1, len(scores)):
        if scores[k] > scores[k - 1]:
            first = None
        elif first is None:
            first = k + 1
    return first


def relieff_ranks(X: np.ndarray, y: np.ndarray, seed: int) -> np.ndarray:
    """(F,) int64 ReliefF rank of every feature (1 = most relevant; ties: lower index first),
    with the paper's m = 1000 and k = 10."""
    from afford.learning.config import PAPER_ITERATIONS
    from afford.learning.relieff import relieff_weights

    weights = relieff_weights(
        X, y, n_iterations=PAPER_ITERATIONS, n_neighbors=10, random_state=seed
    )
    order = np.argsort(-weights, kind="stable")
    ranks = np.empty(order.size, np.int64)
    ranks[order] = np.arange(1, order.size + 1)
    return ranks


def svm(C: float) -> Any:
    """The project's linear SVM on min-max features (``LearningConfig``'s liblinear solver)."""
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import MinMaxScaler
    from sklearn.svm import LinearSVC

    return make_pipeline(MinMaxScaler(), LinearSVC(C=C, dual=False))


def relieff_curve(X, y, order, ns, splits, C) -> list[float]:
    """10-fold accuracy of the SVM on ReliefF's top n, for each n of ``ns``."""
    from sklearn.model_selection import cross_val_score

    from afford.learning.wrapper import fold_accuracies

    out = []
    for n in ns:
        if n <= 21:
            # The wrapper's solver: the same folds and accuracies as cross_val_score, faster.
            acc = fold_accuracies(X, y, order[: n - 1], order[n - 1 : n], splits, C)[0]
        else:
            acc = cross_val_score(svm(C), X[:, np.sort(order[:n])], y, cv=splits)
        out.append(float(acc.mean()))
    return out


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Select, rank, cross-validate the curve, judge the eight scenes: every number of the
    report and its figures in the results (:func:`render` draws them)."""
    from sklearn.model_selection import StratifiedKFold

    from afford.io.datasets import open_dataset
    from afford.learning.wrapper import SequentialForwardSelector
    from afford.perception.layout import feature_name

    sizes = ctx.sizes
    dataset = ctx.dataset("clutter", sizes["episodes"])
    data = open_dataset(dataset)
    X = np.asarray(data.features[:], dtype=np.float32)
    y = (np.asarray(data.outcomes[:, FORWARD]) > 0).astype(np.int64)
    C, cv = float(sizes["C"]), int(sizes["cv"])
    # The candidates: all features, or an evenly spread subset (recorded in SIZES).
    candidates = np.linspace(0, X.shape[1] - 1, min(sizes["candidates"], X.shape[1]))
    candidates = np.unique(candidates.astype(np.int64))
    key = {"dataset": dataset.name, "steps": sizes["steps"], "cv": cv, "C": C,
           "candidates": int(candidates.size)}  # fmt: skip

    def select() -> dict[str, Any]:
        ctx.say(0, 1, f"sequential forward selection over {candidates.size} candidates")
        fit = SequentialForwardSelector(n_features=sizes["steps"], cv=cv, C=C)
        fit.fit(X[:, candidates], y)
        return {"selected": candidates[fit.selected_].tolist(), "scores": fit.scores_.tolist()}

    seqfs = ctx.memo("selection-seqfs", key, select)
    selected = np.asarray(seqfs["selected"], np.int64)
    ranks = ctx.memo(
        "selection-relieff", {"dataset": dataset.name}, lambda: relieff_ranks(X, y, ctx.seed)
    )
    ranks = np.asarray(ranks, np.int64)
    order = np.argsort(ranks, kind="stable")
    n_splits = max(2, min(cv, int(np.bincount(y, minlength=2).min())))
    splits = list(StratifiedKFold(n_splits).split(X, y))
    ns = [n for n in RELIEFF_CURVE_N if n <= X.shape[1]]
    relief = ctx.memo("selection-curve", {**key, "ns": ns},
                      lambda: relieff_curve(X, y, order, ns, splits, C))  # fmt: skip
    curve = [{"method": "seqfs", "n": k + 1, "accuracy": a} for k, a in enumerate(seqfs["scores"])]
    curve += [{"method": "relieff", "n": n, "accuracy": a} for n, a in zip(ns, relief, strict=True)]

    scenes = table6_scenes()
    sweep = ctx.sweep("selection-table6", scenes, behaviours=(FORWARD,))
    truth = sweep.success[:, FORWARD]
    table6 = []
    for method, columns in (("seqfs", selected), ("relieff", order)):
        for n in TABLE6_N[method]:
            if n > columns.size:
                continue
            cols = np.sort(columns[:n])
            model = svm(C).fit(X[:, cols], y)
            predicted = model.predict(sweep.features[:, cols]) > 0
            for k, scene in enumerate(scenes):
                table6.append({"classifier": f"{'Seqfs' if method == 'seqfs' else 'ReliefF'}({n})",
                               "setup": k + 1, "scene": scene.name,
                               "right": bool(predicted[k] == truth[k])})  # fmt: skip
    rows = [
        {
            "rank": k + 1,
            "index": int(j),
            "name": feature_name(int(j)),
            "relieff_rank": int(ranks[j]),
        }  # fmt: skip
        for k, j in enumerate(selected)
    ]
    results = {
        "dataset": dataset.name,
        "episodes": int(X.shape[0]),
        "successes": float(y.mean()),
        "candidates": int(candidates.size),
        "folds": n_splits,
        "ties_from_step": ties_from(seqfs["scores"]),
        "seqfs": rows,
        "curve": curve,
        "table6": table6,
        "table6_truth": [
            {"setup": k + 1, "scene": s.name, "traversable": bool(t)}
            for k, (s, t) in enumerate(zip(scenes, truth, strict=True))
        ],  # fmt: skip
        "paper": {
            "curve": [
                {"method": m, "n": n, "accuracy": a}
                for m, row in FIGURE14_ACCURACY.items()
                for n, a in row.items()
            ],
            "table5_relieff_ranks": list(TABLE5_RELIEFF_RANKS),
            "table6_right": {c: sum(r) for c, r in TABLE6_RIGHT.items()},
        },
        "table6_right": {
            c: sum(r["right"] for r in table6 if r["classifier"] == c)
            for c in dict.fromkeys(r["classifier"] for r in table6)
        },
        # The setups as scene JSON, so that their drawing needs no code of this version.
        "table6_scenes": [scene.to_dict() for scene in scenes],
    }
    acc = {(r["method"], r["n"]): r["accuracy"] for r in curve}
    headline = [
        Headline(
            name=f"{m} {n} feature{'s' if n > 1 else ''}",
            unit="%",
            ours=acc.get((m, n)),
            paper=FIGURE14_ACCURACY[m][n],
        )  # fmt: skip
        for m in ("seqfs", "relieff")
        for n in FIGURE14_ACCURACY[m]
    ]
    return ExperimentOutput(
        results=results,
        headline=headline,
    )


# -- the report -------------------------------------------------------------------------------

#: The figures of the report.
FIGURES = ("figure14.png", "table6_scenes.png")


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: both figures into ``folder``, the body returned.

    Parameters
    ----------
    results : dict
        :func:`run`'s results as ``results.json`` holds them.
    folder : path
        Where ``figure14.png`` and ``table6_scenes.png`` are written.

    Returns
    -------
    Rendered
    """
    folder = Path(folder)
    scenes = [Scene.from_dict(scene) for scene in results["table6_scenes"]]
    truth = np.array([t["traversable"] for t in results["table6_truth"]], dtype=bool)
    save_figure14(results["curve"], results["paper"]["curve"], folder / FIGURES[0])
    save_scenes(scenes, truth, folder / FIGURES[1])
    return Rendered(markdown=selection_markdown(results, results["sizes"]), figures=list(FIGURES))


def save_figure14(
    curve: Sequence[Mapping[str, Any]], paper: Sequence[Mapping[str, Any]], path: Any
) -> None:
    """Figure 14: accuracy against n for both methods (log n axis), the paper's as crosses.

    Parameters
    ----------
    curve, paper : sequence of mapping
        Rows ``method``, ``n``, ``accuracy``: ours (the results' ``curve``) and the paper's
        (``paper.curve``).
    path : path
        The PNG written.
    """
    from matplotlib.figure import Figure

    from afford._files import atomic_savefig

    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    for method, style in (("seqfs", "o-"), ("relieff", "s-")):
        pts = [(r["n"], 100 * r["accuracy"]) for r in curve if r["method"] == method]
        ax.plot(*zip(*pts, strict=True), style, ms=3, label=method)
    for method in dict.fromkeys(r["method"] for r in paper):
        row = [r for r in paper if r["method"] == method]
        ax.plot([r["n"] for r in row], [100 * r["accuracy"] for r in row], "x", ms=8,
                label=f"paper {method}")  # fmt: skip
    ax.set_xscale("log")
    ax.set_xlabel("features n")
    ax.set_ylabel("10-fold accuracy (%)")
    ax.set_title("go-forward: accuracy with the first n features", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    atomic_savefig(path, fig, dpi=120)


def save_scenes(scenes: Sequence[Scene], truth: np.ndarray, path: Any) -> None:
    """Table 6's eight setups from above, titled with go-forward's outcome in the physics.

    Parameters
    ----------
    scenes : sequence of Scene
    truth : (8,) bool
        Go-forward traversable in the physics, per scene.
    path : path
        The PNG written.
    """
    from matplotlib.figure import Figure

    from afford._files import atomic_savefig
    from afford.sim.plot import draw_top_view

    fig = Figure(figsize=(14, 6.5))
    for k, scene in enumerate(scenes):
        ax = fig.add_subplot(2, 4, k + 1)
        draw_top_view(ax, scene)
        ax.set_title(f"{scene.name}: {'traversable' if truth[k] else 'blocked'}", fontsize=8)
    fig.tight_layout()
    atomic_savefig(path, fig, dpi=100)


def selection_markdown(results: dict[str, Any], sizes: dict[str, Any]) -> str:
    """The report's body: Table 5, Figure 14's numbers, Table 6."""
    pct = lambda a: f"{100 * a:.1f} %"  # noqa: E731
    lines = [
        "## Table 5: sequential forward selection for go-forward",
        "",
        f"{results['episodes']} clutter episodes ({pct(results['successes'])} go-forward "
        f"successes), {results['candidates']} candidates, {results['folds']}-fold "
        f"cross-validation, linear SVM C = {sizes['C']:g} on min-max features. The ReliefF "
        "rank of each feature beside it (the paper's ranks in its own Table 5).",
        "",
        "| rank | feature | ReliefF rank | paper's ReliefF rank |",
        "|---:|---|---:|---:|",
    ]
    if results["ties_from_step"] is not None:
        lines[-2:-2] = [
            f"From step {results['ties_from_step']} on, no candidate raised the accuracy: "
            "the best candidates tie and the lowest feature index is taken (scikit-learn's "
            "rule), so those rows say only that nothing more was learned.",
            "",
        ]
    paper = results["paper"]["table5_relieff_ranks"]
    for r in results["seqfs"]:
        theirs = paper[r["rank"] - 1] if r["rank"] <= len(paper) else "-"
        lines.append(f"| {r['rank']} | `{r['name']}` | {r['relieff_rank']} | {theirs} |")
    ours = {(r["method"], r["n"]): r["accuracy"] for r in results["paper"]["curve"]}
    lines += ["", "## Figure 14: accuracy with the first n features", "",
              "| method | n | accuracy | paper |", "|---|---:|---:|---:|"]  # fmt: skip
    for r in results["curve"]:
        p = ours.get((r["method"], r["n"]))
        lines.append(f"| {r['method']} | {r['n']} | {pct(r['accuracy'])} | "
                     f"{'-' if p is None else pct(p)} |")  # fmt: skip
    lines += ["", "Both curves are 10-fold accuracies with features chosen on all the episodes "
              "(as in the paper); the wrapper chose its features by these very folds, so its "
              "curve is optimistic, more so on few episodes.",
              "", "![Figure 14](figure14.png)", "", "## Table 6: eight setups", "",
              "Ground truth: go-forward in the physics. A cell is right (✓) when the "
              "classifier's prediction on the scan equals it, wrong (X) otherwise.",
              ""]  # fmt: skip
    truth = results["table6_truth"]
    lines.append("| classifier | " + " | ".join(f"`{t['scene']}`" for t in truth) + " | right |")
    lines.append("|---|" + "---|" * len(truth) + "---:|")
    lines.append("| physics | " + " | ".join(
        "traversable" if t["traversable"] else "blocked" for t in truth) + " | |")  # fmt: skip
    paper_right = results["paper"]["table6_right"]
    for c, right in results["table6_right"].items():
        cells = [("✓" if r["right"] else "X") for r in results["table6"] if r["classifier"] == c]
        lines.append(f"| {c} | " + " | ".join(cells) + f" | {right} (paper {paper_right[c]}) |")
    lines += ["", "![Table 6's setups](table6_scenes.png)"]
    return "\n".join(lines)
