"""Critical values of one swept quantity over orientations x the seven behaviours (Tables 1, 2).

Shared by ``ramps`` (5.2.2, Table 1: critical slopes) and ``gaps`` (5.2.3, Table 2: critical
widths). One scene per orientation and swept value; ``ctx.sweep`` runs all seven behaviours in
it from the same start (the physics' outcome is the truth) and scans it once (the model's
prediction on those features is the prediction). Along each (orientation, behaviour) sweep
:func:`~afford.experiments.critical.critical_value` finds the first failing value, actual and
predicted; outcomes that come back after it are kept as ``recoveries``, never smoothed away.
Also here: placement relative to a body, the tables, the figure, and the whole run of either
experiment from a :class:`TableExperiment` (:func:`run_table_experiment`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import atomic_savefig
from afford.behaviours import BEHAVIOUR_ANGLES_DEG, BEHAVIOUR_NAMES, DRIVE_DISTANCE_M, N_BEHAVIOURS
from afford.experiments.critical import (
    PAPER_READINGS,
    behaviour_maes,
    critical_value,
    reading_maes,
    relative_error,
    relative_errors,
    rows_mae,
)
from afford.experiments.formatting import percent
from afford.experiments.sweep_active import active_markdown, active_side
from afford.experiments.sweep_sampler import sampler_markdown, sampler_side
from afford.sim.samplers.draws import reach_along_m

__all__ = [
    "TableExperiment",
    "critical_sweep",
    "critical_figure",
    "front_reach_m",
    "grid",
    "paper_rows",
    "run_table_experiment",
    "table_markdown",
]


def grid(start: float, stop: float, step: float) -> list[float]:
    """``start, start + step, ..., stop`` (both ends included), rounded to 1e-9 so that the
    scenes (which key the sweep cache) and results read 0.07, not 0.07000000000000001."""
    if not step > 0 or stop < start:
        raise ValueError(f"need step > 0 and stop >= start, got {start}, {stop}, {step}")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return [round(start + k * step, 9) for k in range(count)]


def front_reach_m(robot: Any, yaw_deg: float) -> float:
    """How far (metres) the footprint of ``robot`` (RobotSpec; ``footprint_m``, wheels
    included) reaches from its centre along ``yaw_deg`` (degrees, 0 = ahead, counter-clockwise):
    its farthest corner projected on that direction. An edge perpendicular to the direction
    and this far away just touches the body."""
    length, width = robot.footprint_m
    yaw = math.radians(yaw_deg)
    return reach_along_m(length / 2, width / 2, math.cos(yaw), math.sin(yaw))


def critical_sweep(
    ctx: Any,
    *,
    build: Callable[[float, float], Any],
    model: Any,
    robot: Any,
    orientations_deg: Sequence[float],
    values: Sequence[float],
    label: str,
    unit: str,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Critical values of every (orientation, behaviour) pair along one sweep of ``values``.

    Parameters
    ----------
    ctx : ExperimentContext
        Runs (and caches) the sweep.
    build : callable
        ``build(value, orientation_deg) -> Scene``.
    model : AffordanceModel
        Predicts on the sweep's (n, 3900) features (it may be another body's).
    robot : RobotSpec or None
        The body that acts and scans (None: the default robot).
    orientations_deg, values : sequence of float
        The obstacle's orientations (degrees) and the swept quantity (ascending).
    label, unit : str
        The sweep's name (cache file, noise seeds); the suffix of the row keys.

    Returns
    -------
    rows : list of dict
        Per orientation (outer) and behaviour (inner): ``orientation_deg``, ``behaviour``
        (name), ``behaviour_index``, ``actual_<unit>`` / ``predicted_<unit>`` (first failing
        value, None if none), ``monotone``, ``recoveries``, ``predicted_monotone``,
        ``predicted_recoveries``, ``reason`` (of the failure at the actual critical value),
        ``actual_outcomes`` / ``predicted_outcomes`` (``"1"`` afforded, ``"0"`` not, per value),
        ``scene`` (Scene JSON at the actual critical value, None if none).
    info : dict
        ``label``, ``orientations_deg``, ``values``, ``n_scenes``, ``n_trials``, ``wall_s``.
    """
    orientations = [float(o) for o in orientations_deg]
    values = [float(v) for v in values]
    scenes = [build(v, o) for o in orientations for v in values]
    started = time.perf_counter()
    sweep = ctx.sweep(label, scenes, behaviours=tuple(range(N_BEHAVIOURS)), robot=robot)
    wall = time.perf_counter() - started
    predicted = np.asarray(model.predict(sweep.features)) > 0
    if predicted.shape != sweep.success.shape:
        raise ValueError(
            f"the model predicts {predicted.shape}, the sweep has {sweep.success.shape}"
        )
    n = len(values)
    rows = []
    for i, orientation in enumerate(orientations):
        first = i * n
        for b in range(N_BEHAVIOURS):
            outcome = sweep.success[first : first + n, b]
            guess = predicted[first : first + n, b]
            actual = critical_value(values, outcome)
            forecast = critical_value(values, guess)
            at = None if actual["critical"] is None else first + values.index(actual["critical"])
            rows.append(
                {
                    "orientation_deg": orientation,
                    "behaviour": BEHAVIOUR_NAMES[b],
                    "behaviour_index": b,
                    f"actual_{unit}": actual["critical"],
                    f"predicted_{unit}": forecast["critical"],
                    "monotone": actual["monotone"],
                    "recoveries": actual["recoveries"],
                    "predicted_monotone": forecast["monotone"],
                    "predicted_recoveries": forecast["recoveries"],
                    "reason": None if at is None else sweep.reasons[at][b],
                    "actual_outcomes": "".join("1" if ok else "0" for ok in outcome),
                    "predicted_outcomes": "".join("1" if ok else "0" for ok in guess),
                    "scene": None if at is None else scenes[at].to_dict(),
                }
            )
    n_trials = len(scenes) * N_BEHAVIOURS
    info = dict(label=label, orientations_deg=orientations, values=values, n_scenes=len(scenes))
    return rows, {**info, "n_trials": n_trials, "wall_s": round(wall, 2)}


def _cell(value: float | None, scale: float, digits: int) -> str:
    return "-" if value is None else f"{value * scale:.{digits}f}"


def table_markdown(
    rows: Sequence[Mapping[str, Any]],
    *,
    unit: str,
    scale: float = 1.0,
    digits: int = 1,
    behaviours: Sequence[str] = BEHAVIOUR_NAMES,
) -> str:
    """Orientations (rows) x behaviours (columns): ``predicted / actual``.

    ``rows`` hold ``orientation_deg``, ``behaviour_index``, ``predicted_<unit>``,
    ``actual_<unit>`` and optionally ``monotone``. ``-`` where no swept value fails; ``*``
    after the actual value where the outcome is not monotone (it succeeds again at some larger
    value). Values are multiplied by ``scale`` (100 for centimetres), ``digits`` decimals.
    """

    def cell(r: Mapping[str, Any] | None) -> str:
        if r is None:
            return ""
        mark = "" if r.get("monotone", True) else "*"
        predicted, actual = r[f"predicted_{unit}"], r[f"actual_{unit}"]
        return f"{_cell(predicted, scale, digits)} / {_cell(actual, scale, digits)}{mark}"

    by_cell = {(r["orientation_deg"], r["behaviour_index"]): r for r in rows}
    lines = [
        "| orientation | " + " | ".join(behaviours) + " |",
        "|---:|" + "---:|" * len(behaviours),
    ]
    for o in sorted({r["orientation_deg"] for r in rows}):
        cells = [cell(by_cell.get((o, b))) for b in range(len(behaviours))]
        lines.append(f"| {o:+.0f} deg | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def paper_rows(
    table: Mapping[int, Sequence[tuple[float | None, float | None]]], unit: str
) -> list[dict[str, Any]]:
    """The paper's table (orientation -> per column (predicted, actual)) as rows of
    :func:`table_markdown` (``behaviour_index`` = the paper's column)."""
    keys = ("orientation_deg", "behaviour_index", f"predicted_{unit}", f"actual_{unit}")
    return [
        dict(zip(keys, (float(o), k, p, a), strict=True))
        for o, cells in sorted(table.items())
        for k, (p, a) in enumerate(cells)
    ]


def _orientation(row: Mapping[str, Any]) -> float:
    return row["orientation_deg"]


def critical_figure(
    rows: Sequence[Mapping[str, Any]],
    *,
    unit: str,
    top: float,
    scale: float = 1.0,
    what: str,
    shown_unit: str,
    name: str,
) -> Any:
    """A matplotlib Figure, one panel per behaviour: the critical value (``*_<unit>`` of
    ``rows`` times ``scale``) against the obstacle's orientation (deg). Actual (physics) solid,
    predicted (model) dashed; a cell where no swept value fails is a triangle at ``top`` (the
    largest swept value, unscaled), open for the actual, filled for the predicted. ``what``
    (``"slope"``), ``shown_unit`` (``"cm"``) and the experiment's ``name`` label it."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(14.0, 3.0))
    axes = figure.subplots(1, N_BEHAVIOURS, sharey=True)
    for b, ax in enumerate(axes):
        mine = sorted((r for r in rows if r["behaviour_index"] == b), key=_orientation)
        x = np.array([r["orientation_deg"] for r in mine], dtype=float)
        for key, style, marker, label, fill in (
            ("actual", "-", "o", "actual (physics)", "none"),
            ("predicted", "--", "x", "predicted (model)", "tab:orange"),
        ):
            values = [r[f"{key}_{unit}"] for r in mine]
            y = np.array([np.nan if v is None else v * scale for v in values], dtype=float)
            colour = "tab:blue" if key == "actual" else "tab:orange"
            ax.plot(x, y, style, marker=marker, color=colour, label=label, ms=4)
            never = np.array([v is None for v in values], dtype=bool)
            if never.any():
                # Predicted a little above the actual, so that both stay visible.
                at = top * scale * (1.0 if key == "actual" else 1.04)
                text = f"{label.split()[0]}: no failure in the sweep"
                ax.plot(x[never], [at] * int(never.sum()), "^", mfc=fill, mec=colour, label=text)
        ax.set(title=BEHAVIOUR_NAMES[b], xlabel="orientation (deg)", xticks=[-45, 0, 45])
        ax.set_ylim(0, top * scale * 1.08)
        ax.grid(lw=0.3)
    axes[0].set_ylabel(f"critical {what} ({shown_unit})", fontsize=8)
    unique = {lab: h for ax in axes for h, lab in zip(*ax.get_legend_handles_labels(), strict=True)}
    figure.legend(list(unique.values()), list(unique), loc="upper right", fontsize=7, ncol=4)
    title = f"{name}: critical {what} against the orientation (solid: physics, dashed: model)"
    figure.suptitle(title, fontsize=10, x=0.02, ha="left")
    figure.tight_layout(rect=(0, 0, 1, 0.9))
    return figure


@dataclasses.dataclass(frozen=True, kw_only=True)
class TableExperiment:
    """What ``ramps`` and ``gaps`` differ in; :func:`run_table_experiment` does the rest.

    Attributes
    ----------
    name, sampler, quantity : str
        The experiment (``"ramps"``, its key in ``paper.ACCURACY``), the sampler of its dataset
        (``"ramp"``), what is swept in words (``"slope"``).
    unit, shown_unit, shown_scale : str, str, float
        Unit of the results (``"m"``: keys ``actual_<unit>``, ``mae_<unit>``), of the report
        (``"cm"``), and ``shown = value * shown_scale`` (100).
    rows_key, table, paper_table : str, str, mapping
        Key of the rows in the results (``"critical_slopes"``); the paper's ``"Table 1"`` and
        its values (``paper.TABLE1_CRITICAL_SLOPES_DEG``).
    build, values : callable
        ``build(value, orientation_deg) -> Scene`` (default robot); ``values(sizes)``: the
        swept values at a scale.
    build_record, choices : dict, str
        The obstacle's fixed build and placement (JSON data); Markdown: what the paper leaves
        open and how it was chosen.
    placed_sampler : str or None
        A sampler of the same obstacles placed as the sweep meets them (``"ramp-ascent"``),
        explored and read beside the paper's (:mod:`afford.experiments.sweep_sampler`); None:
        none.
    """

    name: str
    sampler: str
    quantity: str
    unit: str
    shown_unit: str
    shown_scale: float
    rows_key: str
    table: str
    paper_table: Mapping[int, Sequence[tuple[float | None, float | None]]]
    build: Callable[[float, float], Any]
    values: Callable[[Mapping[str, Any]], list[float]]
    build_record: dict[str, Any]
    choices: str
    placed_sampler: str | None = None


def _counts(rows: Sequence[Mapping[str, Any]], unit: str) -> dict[str, int]:
    """How many cells are known, never fail, are not monotone, or are predicted low or high."""
    pairs = [(r[f"predicted_{unit}"], r[f"actual_{unit}"]) for r in rows]
    both = [(p, a) for p, a in pairs if p is not None and a is not None]
    return {
        "cells": len(rows),
        "both_known": len(both),
        "actual_never_fails": sum(a is None for _p, a in pairs),
        "predicted_never_fails": sum(p is None for p, _a in pairs),
        "non_monotone": sum(not r["monotone"] for r in rows),
        "predicted_non_monotone": sum(not r["predicted_monotone"] for r in rows),
        "predicted_below_actual": sum(p < a for p, a in both),
        "predicted_above_actual": sum(p > a for p, a in both),
    }


def _nonmonotone_lines(rows: Sequence[Mapping[str, Any]], spec: TableExperiment) -> list[str]:
    """One Markdown bullet per cell whose physics outcome comes back after its first failure."""
    k, u = spec.shown_scale, spec.shown_unit
    return [
        f"- orientation {r['orientation_deg']:+.0f} deg, {r['behaviour']}: fails first at "
        f"{r[f'actual_{spec.unit}'] * k:g} {u} ({r['reason']}), succeeds again at "
        f"{', '.join(f'{v * k:g}' for v in r['recoveries'])} {u}; outcomes along the sweep "
        f"`{r['actual_outcomes']}`"
        for r in rows
        if not r["monotone"]
    ]


def _scaled(value: float | None, k: float) -> float | None:
    return None if value is None else value * k


def _headline(
    spec: TableExperiment,
    mean: Mapping[str, Any],
    mae: float | None,
    paper_mae: float,
    forward: Mapping[str, Any] | None,
    readings: Mapping[str, Mapping[str, Any]],
    active: Mapping[str, Any] | None = None,
    placed: Mapping[str, Any] | None = None,
) -> list[Any]:
    """The rows ``afford reproduce`` sets beside the paper's (shown units: %, deg or cm)."""
    from afford.experiments.paper import ACCURACY
    from afford.experiments.registry import Headline

    k, shown = spec.shown_scale, spec.shown_unit
    heads = [
        Headline(name="mean accuracy", unit="%", ours=mean["accuracy"], paper=ACCURACY[spec.name]),
        Headline(name="mean balanced accuracy", unit="%", ours=mean["balanced_accuracy"]),
        Headline(name="mean majority baseline", unit="%", ours=mean["baseline"]),
        Headline(
            name=f"critical {spec.quantity} MAE",
            unit=shown,
            ours=_scaled(mae, k),
            paper=paper_mae * k,
        ),
    ]
    theirs = spec.paper_table.get(0, ((None, None),))[0]
    for key, index in (("actual", 1), ("predicted", 0)) if forward is not None else ():
        heads.append(
            Headline(
                name=f"{key} critical {spec.quantity}, turn+0, orientation 0",
                unit=shown,
                ours=_scaled(forward[f"{key}_{spec.unit}"], k),
                paper=_scaled(theirs[index], k),
            )
        )
    # After the rows earlier runs have, so that an index over old and new runs lines them up.
    heads.extend(
        Headline(
            name=f"critical {spec.quantity} MAE, {reading}",
            unit=shown,
            ours=_scaled(numbers["mae"], k),
            paper=paper_mae * k,
        )
        for reading, numbers in readings.items()
    )
    inner = next(iter(PAPER_READINGS))
    sides: list[tuple[str, Mapping[str, Any]]] = []
    if active is not None:
        sides.append(("active exploration", active))
        if "trees" in active:  # after the SVM's rows, as above
            sides.append(("active exploration, boosted trees", active["trees"]))
    if placed is not None:  # after the active rows, as above
        sides.append((f"{placed['sampler']} training", placed))
        sides.append((f"{placed['sampler']} training, boosted trees", placed["trees"]))
        if "active" in placed:  # after the placed rows, as above
            active_placed = placed["active"]
            sides.append((f"{placed['sampler']} active training", active_placed))
            sides.append(
                (f"{placed['sampler']} active training, boosted trees", active_placed["trees"])
            )
    for label, side in sides:
        for name, value in (
            (label, side[f"mae_{spec.unit}"]),
            (f"{label}, {inner}", side[f"mae_{spec.unit}_three_behaviours"][inner]["mae"]),
        ):
            heads.append(
                Headline(
                    name=f"critical {spec.quantity} MAE, {name}",
                    unit=shown,
                    ours=_scaled(value, k),
                    paper=paper_mae * k,
                )
            )
    return heads


def _mae_breakdown(
    results: Mapping[str, Any],
    spec: TableExperiment,
    fmt: Callable[[float | None], str],
    paper_mae: float,
    paper_n: int,
) -> list[str]:
    """The MAE per behaviour and over each reading of the paper's three arrows."""
    u = spec.unit
    per = results[f"mae_{u}_by_behaviour"]
    lines = [
        "Per behaviour (over the orientations with both values):",
        "",
        "| " + " | ".join(["", *per]) + " |",
        "|---|" + "---:|" * len(per),
        "| MAE | " + " | ".join(fmt(v["mae"]) for v in per.values()) + " |",
        "| cells | " + " | ".join(str(v["cells"]) for v in per.values()) + " |",
        "",
        f"The paper's {spec.table} has three behaviours, the forward drive and two slanted arrows "
        "the text does not name; over three of ours, like for like (paper: "
        f"{fmt(paper_mae)} over {paper_n} cells):",
        "",
    ]
    for reading, numbers in results[f"mae_{u}_three_behaviours"].items():
        lines.append(f"- {reading}: {fmt(numbers['mae'])} over {numbers['cells']} cells")
    ours, paper = results["relative_error"], results["paper_relative_error"]
    lines += [
        "",
        "Relative to the actual critical value (the mean of |predicted - actual| / actual over "
        "the cells with both), which sets bodies with different critical values side by side: "
        f"{percent(ours['all seven']['error'])} over all seven, "
        f"{percent(ours['turn-20, turn+0, turn+20']['error'])} over turn-20, turn+0, turn+20; "
        f"the paper's {spec.table} {percent(paper['error'])} over its {paper['cells']} cells.",
    ]
    return [*lines, ""]


def run_table_experiment(ctx: Any, spec: TableExperiment) -> Any:
    """Explore, learn, cross-validate and sweep ``spec``'s table: an ExperimentOutput whose
    results hold every number of the report (:func:`render_table_experiment` writes it)."""
    from afford.config import to_dict
    from afford.experiments.clutter import learn_sampler
    from afford.experiments.paper import ACCURACY, TABLE_BEHAVIOURS, table_mae
    from afford.experiments.registry import ExperimentOutput
    from afford.sim.robot import RobotSpec

    sizes, u = ctx.sizes, spec.unit
    started = time.perf_counter()
    dataset, learned, accuracy = learn_sampler(ctx, spec.sampler)
    learn_wall = time.perf_counter() - started
    mean = learned.mean
    values, orientations = spec.values(sizes), [float(o) for o in sizes["orientations_deg"]]

    def sweep_with(model: Any) -> tuple[list[dict[str, Any]], dict[str, Any]]:
        """The sweep read with ``model`` (cached: a second model reads the same scenes, scans
        and physics)."""
        return critical_sweep(
            ctx,
            build=spec.build,
            model=model,
            robot=None,
            orientations_deg=orientations,
            values=values,
            label=f"{spec.name}-critical",
            unit=u,
        )

    rows, info = sweep_with(learned.model)
    info["dataset_and_model_wall_s"] = round(learn_wall, 2)
    mae, _ = rows_mae(rows, u)
    active = active_side(ctx, spec, read=lambda model: sweep_with(model)[0], random_rows=rows)
    placed = sampler_side(
        ctx, spec, read=lambda model: sweep_with(model)[0], random_rows=rows, paper_dataset=dataset
    )
    paper_mae, paper_n = table_mae(spec.paper_table)
    counts = _counts(rows, u)
    keep = ("orientation_deg", "behaviour", f"actual_{u}", "recoveries", "actual_outcomes")
    forward = {(r["orientation_deg"], r["behaviour_index"]): r for r in rows}.get((0.0, 3))
    results = {
        "dataset": dataset.name,
        "accuracy": accuracy,
        "mean": mean,
        spec.rows_key: rows,
        f"mae_{u}": mae,
        f"mae_{u}_by_behaviour": behaviour_maes(rows, u),
        f"mae_{u}_three_behaviours": reading_maes(rows, u),
        "counts": counts,
        "non_monotone": [{key: r[key] for key in keep} for r in rows if not r["monotone"]],
        "paper_table": {
            "behaviours": list(TABLE_BEHAVIOURS),
            "rows": paper_rows(spec.paper_table, u),
        },
        "paper_mae": paper_mae,
        "paper_mae_cells": paper_n,
        "relative_error": relative_errors(rows, u),
        "paper_relative_error": dict(
            zip(("error", "cells"), relative_error(paper_rows(spec.paper_table, u), u), strict=True)
        ),
        "paper_accuracy": ACCURACY[spec.name],
        "sweep": {**info, "n_values": len(values)},
        "behaviours": {"turn_deg": list(BEHAVIOUR_ANGLES_DEG), "drive_m": DRIVE_DISTANCE_M},
        "build": spec.build_record,
        "robot": to_dict(RobotSpec()),
        "active": active,
        **({"placed": placed} if placed is not None else {}),
    }
    heads = _headline(spec, mean, mae, paper_mae, forward, reading_maes(rows, u), active, placed)
    return ExperimentOutput(results=results, headline=heads)


#: The figures of a table experiment's report.
TABLE_FIGURES = ("accuracy.png", "critical.png")


def render_table_experiment(results: dict[str, Any], folder: Path, spec: TableExperiment) -> Any:
    """The report of ``spec``'s table experiment from its ``results.json`` alone: the figures
    written into ``folder`` and the Markdown body (an ``afford.experiments.registry.Rendered``)."""
    from afford.experiments.clutter import accuracy_markdown
    from afford.experiments.figures import save_accuracy_figure
    from afford.experiments.paper import ACCURACY, TABLE_BEHAVIOURS
    from afford.experiments.registry import Rendered

    folder = Path(folder)
    sizes, u, k = results["sizes"], spec.unit, spec.shown_scale
    accuracy, mean, rows = results["accuracy"], results["mean"], results[spec.rows_key]
    mae, counts, info = results[f"mae_{u}"], results["counts"], results["sweep"]
    paper_mae, paper_n = results["paper_mae"], results["paper_mae_cells"]
    n_both = rows_mae(rows, u)[1]
    values, orientations = spec.values(sizes), [float(o) for o in sizes["orientations_deg"]]
    forward = {(r["orientation_deg"], r["behaviour_index"]): r for r in rows}.get((0.0, 3))
    theirs = spec.paper_table.get(0, ((None, None),))[0]
    title = f"{spec.name}: {sizes['cv']}-fold cross-validation on {sizes['episodes']} episodes"
    save_accuracy_figure(accuracy, folder / "accuracy.png", title=title)
    shown = f"{spec.quantity} ({spec.shown_unit})"
    figure = critical_figure(
        rows,
        unit=u,
        top=values[-1],
        scale=k,
        what=spec.quantity,
        shown_unit=spec.shown_unit,
        name=spec.name,
    )
    atomic_savefig(folder / "critical.png", figure, dpi=120)

    def fmt(value: float | None) -> str:
        return "-" if value is None else f"{value * k:.2f} {spec.shown_unit}"

    # Degrees to 0.1 (the paper's 0.5 deg steps), centimetres whole (its 1 cm steps).
    table = functools.partial(table_markdown, unit=u, scale=k, digits=int(spec.unit == "deg"))
    head_on = []
    if forward is not None:
        head_on = [
            f"Head-on (orientation 0, turn+0) the paper's robot fails from {fmt(theirs[1])} "
            f"(predicted {fmt(theirs[0])}), ours from {fmt(forward[f'actual_{u}'])} (predicted "
            f"{fmt(forward[f'predicted_{u}'])}): the bodies and their physics differ, so the "
            "tables are compared through their own prediction errors, not value for value.",
            "",
        ]
    body = [
        "## Accuracy per behaviour",
        "",
        f"{sizes['cv']}-fold cross-validation on {sizes['episodes']} `{spec.sampler}` episodes, "
        f"the {sizes['n_relevant']} most relevant features (ReliefF), C = {sizes['C']:g}: mean "
        f"accuracy {100 * mean['accuracy']:.1f} % (paper: about {100 * ACCURACY[spec.name]:.0f}"
        " %). Most sampled scenes are traversable, so read it beside the balanced accuracy and "
        "the majority baseline.",
        "",
        accuracy_markdown(accuracy),
        "",
        "![accuracy per behaviour](accuracy.png)",
        "",
        f"## Critical {spec.quantity}s ({spec.table})",
        "",
        f"Predicted / actual critical {shown}: the smallest swept value at which the model says "
        "not afforded / at which the behaviour fails in the physics. `-`: no swept value fails; "
        "`*`: the physics' outcome is not monotone (listed below).",
        "",
        table(rows),
        "",
        f"Mean absolute error over the {n_both} cells with both values: **{fmt(mae)}** "
        f"(paper's {spec.table}: {fmt(paper_mae)} over its {paper_n} cells). Predicted below "
        f"actual in {counts['predicted_below_actual']} cells (cautious), above in "
        f"{counts['predicted_above_actual']} (daring); no swept value fails in the physics in "
        f"{counts['actual_never_fails']} cells, in the model in {counts['predicted_never_fails']}.",
        "",
        *_mae_breakdown(results, spec, fmt, paper_mae, paper_n),
        *head_on,
        f"The paper's {spec.table} (three behaviours, drawn as arrows; the text does not say "
        "which turns the slanted ones are, so they are shown verbatim):",
        "",
        table(paper_rows(spec.paper_table, u), behaviours=TABLE_BEHAVIOURS),
        "",
        "![critical values against the orientation](critical.png)",
        "",
        "### Where the outcome is not monotone",
        "",
        "The critical value is the first failing value; values at which the behaviour succeeds "
        "again are listed here (and in `results.json`), not smoothed away.",
        "",
        *(_nonmonotone_lines(rows, spec) or ["- none: every outcome is monotone."]),
        "",
        *active_markdown(results, spec, fmt, table),
        *sampler_markdown(results, spec, fmt, table),
        "### Choices",
        "",
        spec.choices.strip(),
        f"- grid: orientations {', '.join(f'{o:+g}' for o in orientations)} deg; "
        f"{spec.quantity} {values[0] * k:g}..{values[-1] * k:g} {spec.shown_unit} in "
        f"{len(values)} steps; {info['n_scenes']} scenes, {info['n_trials']} behaviour trials "
        f"(sweep {info['wall_s']:.1f} s; dataset and model {info['dataset_and_model_wall_s']:.1f}"
        " s; cached ones are only read back).",
    ]
    return Rendered(markdown="\n".join(body), figures=list(TABLE_FIGURES))
