"""Active exploration beside the paper's random one in ``ramps`` and ``gaps`` (issue 28).

The paper's robot learns its Tables 1 and 2 from random exploration (Algorithm 1). Here the
same experiment also learns from an active run of the same size (``afford explore --strategy
active``, docs/exploration.md: after a random first round, each round's episodes are the
scanned candidates the model of the rounds before is least sure of) and reads that model on
the same sweep: the same scenes, the same scans and noise, the same physics (the sweep is
cached by its label, so nothing is run twice); only the predictions differ. The report sets
the two side by side (:func:`active_markdown`).

The active run is also learned by boosted trees (:func:`active_trees`: ``afford learn
--learner hgb --tree-features 320 --tree-models 5``), read on the same sweep
(``active["trees"]``): the learner is the other lever measured (docs/experiments.md, "What
keeps the critical values off").

The active models are not cross-validated: their episodes are chosen near the boundary, so
their accuracy says nothing about a random scene's; the sweep is the comparison.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from afford.behaviours import BEHAVIOUR_NAMES
from afford.experiments.critical import (
    PAPER_READINGS,
    behaviour_maes,
    reading_maes,
    relative_errors,
    rows_mae,
)
from afford.experiments.formatting import percent

__all__ = [
    "ACTIVE_TREES_MODELS",
    "ACTIVE_TREES_N_RELEVANT",
    "EXPERIMENT_POOL_FACTOR",
    "active_markdown",
    "active_settings",
    "active_side",
    "active_trees",
    "checked_reader",
    "dataset_side",
    "merged_rows",
    "run_settings",
    "side_rows",
    "sweep_errors",
    "trees_command",
    "trees_phrase",
]


#: The side-by-side active runs' pool, in rounds. Pinned here (``afford explore``'s default
#: is now 1.5 rounds) so that the committed runs keep their cache keys and numbers.
EXPERIMENT_POOL_FACTOR = 2


#: The boosted trees read beside the active side's SVM: on ReliefF's 320 most relevant
#: features per behaviour, the mean of five models stopped early on their own splits. Both
#: were chosen on held-out random episodes, not on a sweep or the boxes (docs/benchmarks.md:
#: on 320 the trees score as well as on every feature in a fifth of the fit,
#: bench/bench_tree_features.py; the mean of five scores above the single models' mean,
#: bench/bench_tree_models.py).
ACTIVE_TREES_N_RELEVANT = 320
ACTIVE_TREES_MODELS = 5


def active_trees(n_relevant: int | None = ACTIVE_TREES_N_RELEVANT) -> Any:
    """The :class:`~afford.learning.BoostingConfig` of the trees beside the active side
    (``ACTIVE_TREES_MODELS`` averaged models on ReliefF's ``n_relevant``; None: every
    feature)."""
    from afford.learning import BoostingConfig

    return BoostingConfig(n_relevant=n_relevant, n_models=ACTIVE_TREES_MODELS)


def trees_command(learner: Mapping[str, Any]) -> str:
    """The ``afford learn`` command line of a trees ``learner`` record (``learner_of``'s),
    for the reports: its ``--tree-features`` and ``--tree-models`` where set."""
    config = learner.get("config", {})
    command = "afford learn --learner hgb"
    if config.get("n_relevant") is not None:
        command += f" --tree-features {config['n_relevant']}"
    if config.get("n_models", 1) > 1:
        command += f" --tree-models {config['n_models']}"
    return command


def trees_phrase(learner: Mapping[str, Any]) -> str:
    """The reports' words for a trees ``learner`` record: its command, and its features."""
    on = learner.get("config", {}).get("n_relevant")
    return f"`{trees_command(learner)}`" + ("" if on else ", on every feature")


def active_settings(round_size: int, *, n_relevant: int, C: float) -> dict[str, Any]:
    """The keyword arguments of a side-by-side active run (:meth:`ExperimentContext.dataset`'s
    ``active``): rounds of ``round_size`` with a pool of two rounds (``EXPERIMENT_POOL_FACTOR``)
    and ``afford explore --strategy active``'s re-selection, the experiment's learner
    (``n_relevant``, ``C``) scoring the candidates."""
    from afford.data.active import DEFAULT_RESELECT_EVERY
    from afford.learning import LearningConfig

    return {
        "round_size": int(round_size),
        "pool": EXPERIMENT_POOL_FACTOR * int(round_size),
        "reselect_every": DEFAULT_RESELECT_EVERY,
        "scorer": LearningConfig(n_relevant=int(n_relevant), C=float(C)),
    }


def run_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    """What results record of :func:`active_settings`: the round, the pool and the
    re-selection (the scorer is the experiment's learner, recorded with its sizes)."""
    return {k: v for k, v in settings.items() if k != "scorer"}


def active_side(
    ctx: Any,
    spec: Any,
    *,
    read: Callable[[Any], list[dict[str, Any]]],
    random_rows: Sequence[Mapping[str, Any]],
    sampler: str | None = None,
    extra: Callable[[Any], Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """Explore actively, learn and read the model on ``spec``'s sweep.

    Parameters
    ----------
    ctx : ExperimentContext
    spec : TableExperiment
        ``ramps``' or ``gaps``' (its sampler, build, unit and sweep label).
    read : callable
        ``read(model) -> rows``: the random side's sweep (the same scenes, scans and physics,
        cached) read with another model (``sweep_tables.critical_sweep``'s rows).
    random_rows : sequence of dict
        The random side's rows (their ``actual_<unit>``: the physics, shared).
    sampler : str, optional
        The sampler explored (default ``spec.sampler``; the placed side's ``placed_sampler``).
    extra : callable, optional
        :func:`dataset_side`'s: more scores of each model.

    Returns
    -------
    dict
        ``dataset`` (name), ``settings`` (round, pool, re-selection), ``success_rate`` (per
        behaviour, the active run's trials), ``rows`` (per orientation and behaviour:
        ``orientation_deg``, ``behaviour``, ``behaviour_index``, ``predicted_<unit>``,
        ``predicted_outcomes``), ``mae_<unit>``, ``mae_<unit>_by_behaviour``,
        ``mae_<unit>_three_behaviours``, ``relative_error`` (:func:`sweep_errors`); ``trees``:
        the same for boosted trees learned from the active run, and their ``learner``.
    """
    sizes = ctx.sizes
    settings = active_settings(sizes["active_round"], n_relevant=sizes["n_relevant"], C=sizes["C"])
    path = ctx.dataset(sampler or spec.sampler, int(sizes["episodes"]), active=settings)
    side = dataset_side(ctx, spec, path, checked_reader(spec, read, random_rows), extra)
    return {"dataset": side.pop("dataset"), "settings": run_settings(settings), **side}


def dataset_side(
    ctx: Any,
    spec: Any,
    path: Any,
    read: Callable[[Any], list[dict[str, Any]]],
    extra: Callable[[Any], Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """One dataset's side of a sweep: the experiment's SVM and :func:`active_trees` learned
    from the dataset at ``path`` (cached by the context, not cross-validated), each read on
    the sweep with ``read`` (:func:`checked_reader`'s).

    Returns
    -------
    dict
        ``dataset`` (name), ``success_rate`` (per behaviour, the dataset's trials), the SVM's
        :func:`sweep_errors`, and ``trees``: the trees' ``learner`` and :func:`sweep_errors`;
        with ``extra``, each model's ``extra(model)`` after its own (the SVM's after
        ``trees``).
    """
    from afford.io.datasets import open_dataset
    from afford.learning.workflow import learner_of

    sizes, u = ctx.sizes, spec.unit
    learned = ctx.learned(path, n_relevant=int(sizes["n_relevant"]), C=float(sizes["C"]), cv=0)
    trees = ctx.learned(path, boosting=active_trees(), cv=0)
    data = open_dataset(path)
    success = np.asarray(data.outcomes)[data.done].astype(np.float64).mean(axis=0)
    side = {
        "dataset": path.name,
        "success_rate": [float(s) for s in success],
        **sweep_errors(read(learned.model), u),
        "trees": {"learner": learner_of(active_trees()), **sweep_errors(read(trees.model), u)},
    }
    if extra is not None:
        side |= extra(learned.model)
        side["trees"] |= extra(trees.model)
    return side


def checked_reader(
    spec: Any,
    read: Callable[[Any], list[dict[str, Any]]],
    random_rows: Sequence[Mapping[str, Any]],
) -> Callable[[Any], list[dict[str, Any]]]:
    """``read``, checked to have read the random side's sweep: another model's rows must agree
    with ``random_rows`` on the physics (``actual_<unit>``) cell for cell."""
    u = spec.unit

    def read_checked(model: Any) -> list[dict[str, Any]]:
        rows = read(model)
        for mine, theirs in zip(rows, random_rows, strict=True):
            if mine[f"actual_{u}"] != theirs[f"actual_{u}"]:
                raise RuntimeError(f"{spec.name}: another side's sweep differs from the random")
        return rows

    return read_checked


def side_rows(
    results: Mapping[str, Any],
    sides: Sequence[Mapping[str, Any]],
    u: str,
    fmt: Callable[[float | None], str],
) -> list[str]:
    """The Markdown rows of a side-by-side MAE table, one column per side (each a
    :func:`sweep_errors` dict, or the results themselves for the random side): over all seven,
    over each of the paper's readings, per behaviour, and the relative errors."""

    def row(label: str, cells: Sequence[str]) -> str:
        return f"| {label} | " + " | ".join(cells) + " |"

    lines = [row("all seven behaviours", [fmt(side[f"mae_{u}"]) for side in sides])]
    for reading in PAPER_READINGS:
        three = [fmt(side[f"mae_{u}_three_behaviours"][reading]["mae"]) for side in sides]
        lines.append(row(reading, three))
    for name in BEHAVIOUR_NAMES:
        lines.append(row(name, [fmt(side[f"mae_{u}_by_behaviour"][name]["mae"]) for side in sides]))
    paper = percent(results["paper_relative_error"]["error"])
    for label in ("all seven", "turn-20, turn+0, turn+20"):
        relative = [percent(side["relative_error"][label]["error"]) for side in sides]
        lines.append(row(f"relative error, {label} (the paper's: {paper})", relative))
    return lines


def sweep_errors(rows: Sequence[Mapping[str, Any]], u: str) -> dict[str, Any]:
    """A model's reading of the sweep: its ``rows`` (per orientation and behaviour, the
    prediction), ``mae_<u>``, ``mae_<u>_by_behaviour``, ``mae_<u>_three_behaviours`` and
    ``relative_error``."""
    keep = ("orientation_deg", "behaviour", "behaviour_index", f"predicted_{u}")
    return {
        "rows": [
            {**{k: r[k] for k in keep}, "predicted_outcomes": r["predicted_outcomes"]} for r in rows
        ],
        f"mae_{u}": rows_mae(rows, u)[0],
        f"mae_{u}_by_behaviour": behaviour_maes(rows, u),
        f"mae_{u}_three_behaviours": reading_maes(rows, u),
        "relative_error": relative_errors(rows, u),
    }


def merged_rows(
    random_rows: Sequence[Mapping[str, Any]], active: Mapping[str, Any], unit: str
) -> list[dict[str, Any]]:
    """The random side's rows with another side's predictions (the active or placed run's model)
    in place of its own."""
    return [
        {**r, f"predicted_{unit}": a[f"predicted_{unit}"]}
        for r, a in zip(random_rows, active["rows"], strict=True)
    ]


def active_markdown(
    results: Mapping[str, Any],
    spec: Any,
    fmt: Callable[[float | None], str],
    table: Callable[..., str],
) -> list[str]:
    """The report's side-by-side section (no lines for results from before it existed)."""
    active = results.get("active")
    if active is None:
        return []
    u = spec.unit
    rows = results[spec.rows_key]
    merged = merged_rows(rows, active, u)
    settings = active["settings"]
    trees = active.get("trees")
    trees_learner = trees_phrase(trees["learner"]) if trees else ""
    lines = [
        "## Active exploration, side by side (beyond the paper)",
        "",
        f"The same learner on an active run of the same {results['sizes']['episodes']} episodes "
        f"(`afford explore --strategy active --round {settings['round_size']} --pool "
        f"{settings['pool']} --reselect-every {settings['reselect_every']}`: a random first "
        "round, then each round's episodes the scanned candidates the model so far is least "
        f"sure of; dataset `{active['dataset']}`), read on the same sweep (the same scenes, "
        "scans and physics). Its trials succeed less often (per behaviour "
        + ", ".join(f"{100 * s:.1f} %" for s in active["success_rate"])
        + "): it spends them nearer the boundary.",
        "",
        *(
            [
                f"The active run is also learned by boosted trees ({trees_learner}; column "
                "`active, trees`).",
                "",
            ]
            if trees
            else []
        ),
        "| MAE | random (the paper's setup) | active |" + (" active, trees |" if trees else ""),
        "|---|---:|---:|" + ("---:|" if trees else ""),
    ]

    lines += side_rows(results, [results, active, *([trees] if trees else [])], u, fmt)
    lines += [
        "",
        f"Predicted (active) / actual critical {spec.quantity} ({spec.shown_unit}):",
        "",
        table(merged),
        "",
    ]
    return lines
