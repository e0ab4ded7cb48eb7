"""The ``bodies`` experiment's comparisons (ratios to the body, what scales with what, body A's
model on body B's scans), report and figures; :mod:`afford.experiments.bodies` measures (and
imports this module, never the reverse).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from afford._files import atomic_savefig

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "FIGURES",
    "QUANTITIES",
    "RATIO_TO",
    "cross_rows",
    "expected_errors",
    "headline_values",
    "ratios",
    "report_markdown",
    "bodies_figure",
    "save_figures",
    "scaling",
]

#: The report's figure: ``run`` lists it in the results, :func:`save_figures` writes it.
FIGURES = ("bodies.png",)
#: The critical quantities: key, label, unit, and the side of the critical value that is afforded
#: ("above": a higher / farther box passes; "below": a shallower ramp, narrower gap is crossed).
QUANTITIES: tuple[tuple[str, str, str, str], ...] = (
    ("drive_under_height", "drive-under height", "m", "above"),
    ("aperture", "aperture (2 x pass-through half-width)", "m", "above"),
    ("go_forward_depth", "go-forward depth", "m", "above"),
    ("slope", "critical ramp slope (turn+0, head-on)", "deg", "below"),
    ("gap", "critical gap width (turn+0, head-on)", "m", "below"),
)

#: The body dimensions each quantity's ratios are to (the first is the one it is read against).
RATIO_TO: dict[str, tuple[str, ...]] = {
    "drive_under_height": ("height_m",),
    "aperture": ("width_m",),
    "go_forward_depth": ("reach_m",),
    "slope": ("approach_angle_deg", "push_limit_deg"),
    "gap": ("front_reach_m", "wheel_diameter_m", "wheel_pitch_m"),
}

#: What a ratio's dimension is, in words (the report's table).
DIMENSION_TEXT = {
    "height_m": "overall height (top of the scanner housing)",
    "width_m": "overall width (chassis or tyres, the wider)",
    "reach_m": "drive distance 0.70 m + half the overall length",
    "approach_angle_deg": "approach angle (front tyre to chassis front edge)",
    "push_limit_deg": "slope where the motors' push equals the weight's pull",
    "front_reach_m": "front tyre's leading point ahead of the centre of mass",
    "wheel_diameter_m": "wheel diameter",
    "wheel_pitch_m": "distance between neighbouring axles",
}
UNITS = {key: unit for key, _label, unit, _side in QUANTITIES}
SIDES = {key: side for key, _label, _unit, side in QUANTITIES}
#: The critical quantities that decide each sampler's outcomes (for the expected error).
SAMPLER_QUANTITIES = {"hanging": ("drive_under_height", "aperture"), "ramp": ("slope",)}
SAMPLER_QUANTITIES["gap"] = ("gap",)


def _resolved(difference: float, step: float) -> bool:
    """A difference of at least one sweep step (the values lie on the sweep's grid)."""
    return abs(difference) >= step - 1e-9


def ratios(values: Mapping[str, Any], dims: Mapping[str, float]) -> dict[str, Any]:
    """Each quantity's actual and predicted value as a ratio to the body dimensions of
    :data:`RATIO_TO`: ``{quantity: {dimension: {"actual": r, "predicted": r}}}`` (None where
    the value is None)."""
    out: dict[str, Any] = {}
    for key, dimensions in RATIO_TO.items():
        out[key] = {
            d: {
                w: None if values[key][w] is None else values[key][w] / dims[d]
                for w in ("actual", "predicted")
            }
            for d in dimensions
        }
    return out


def _spread(values: Sequence[float]) -> float | None:
    """(max - min) / mean: how much a positive quantity varies across the bodies."""
    ok = len(values) >= 2 and min(values) > 0
    return float((max(values) - min(values)) / np.mean(values)) if ok else None


def scaling(entries: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """What each quantity scales with across the bodies, measured.

    For each quantity the spread ((max - min) / mean over the bodies) of its actual value and of
    its ratio to each candidate dimension. A dimension it scales with keeps the ratio nearly
    constant while the value itself changes; ``best`` is the candidate with the smallest ratio
    spread among the dimensions that differ between the bodies, or None when the value itself
    varies less than every such ratio, or fewer than two bodies have a value.
    """
    out = {}
    for key, dims in RATIO_TO.items():
        have = [e for e in entries if e["critical"][key]["actual"] is not None]
        value_spread = _spread([e["critical"][key]["actual"] for e in have])
        ratio_spread = {d: _spread([e["ratios"][key][d]["actual"] for e in have]) for d in dims}
        # A dimension the same for every body cannot explain a change of the value.
        varies = {d for d in dims if (_spread([e["dimensions"][d] for e in have]) or 0) > 1e-9}
        known = {d: s for d, s in ratio_spread.items() if s is not None and d in varies}
        best = min(known, key=known.get) if known else None
        if best is not None and value_spread is not None and value_spread <= known[best]:
            best = None
        out[key] = {
            "bodies": [e["name"] for e in have],
            "value_spread": value_spread,
            "ratio_spread": ratio_spread,
            "best": best,
        }
    return out


def _difference(x: float | None, y: float | None) -> float | None:
    return None if x is None or y is None else x - y


def cross_rows(
    critical: Mapping[tuple[str, str], Mapping[str, Any]], resolution: Mapping[str, float]
) -> list[dict[str, Any]]:
    """The cross-body table: body A's model on body B's scans, against the body difference.

    ``critical`` maps ``(model_body, scan_body)`` to ``{quantity: {"actual", "predicted"}}`` for
    every ordered pair, ``(B, B)`` included; ``resolution`` gives each quantity's sweep step.
    Per pair A != B and quantity the row holds ``actual`` (B's physics), ``predicted_own`` (B's
    model), ``predicted`` (A's model on B's scans), ``actual_model_body`` (A's physics),
    ``error`` (predicted - actual), ``own_error``, ``expected_error`` (A's actual - B's actual:
    the error of a model that carries A's affordance over whatever it sees), ``carried_over``
    (error / expected error), ``direction`` (``"as expected"``, ``"opposite"``, ``"none"``,
    ``"no body difference"``, ``"unknown"``: a value missing) and ``error_kind``
    (``"optimistic"``: A's model affords what B cannot do, ``"pessimistic"``, None).
    """
    bodies = sorted({b for _, b in critical})
    pairs = [(a, b) for a in bodies for b in bodies if a != b and (a, b) in critical]
    rows = []
    for a, b in pairs:
        for key, _label, _unit, side in QUANTITIES:
            actual, own = critical[(b, b)][key]["actual"], critical[(b, b)][key]["predicted"]
            predicted = critical[(a, b)][key]["predicted"]
            model_actual = critical[(a, a)][key]["actual"]
            error, expected = _difference(predicted, actual), _difference(model_actual, actual)
            step = resolution[key]
            row = {"model_body": a, "scan_body": b, "quantity": key, "actual": actual}
            row |= {"predicted_own": own, "predicted": predicted, "actual_model_body": model_actual}
            row |= {
                "error": error,
                "own_error": _difference(own, actual),
                "expected_error": expected,
            }
            row |= {"carried_over": None, "direction": "unknown", "error_kind": None}
            if error is not None and _resolved(error, step):
                # Afforded above the critical value: predicting it lower affords too much.
                optimistic = (error < 0) == (side == "above")
                row["error_kind"] = "optimistic" if optimistic else "pessimistic"
            if expected is not None and error is not None:
                if not _resolved(expected, step):
                    row["direction"] = "no body difference"
                else:
                    row["carried_over"] = error / expected
                    if not _resolved(error, step):
                        row["direction"] = "none"
                    else:
                        same = (error > 0) == (expected > 0)
                        row["direction"] = "as expected" if same else "opposite"
            rows.append(row)
    return rows


def expected_errors(
    rows: Sequence[dict[str, Any]],
    entries: Mapping[str, Mapping[str, Any]],
    resolution: Mapping[str, float],
) -> dict[str, Any]:
    """Add to each cross-body accuracy row (model of A on the episodes of B) ``expected``: the
    go-forward error the two bodies' actual critical values predict (``"false afforded"`` when
    A affords more than B: lower drive-under height, narrower aperture, steeper slope, wider
    gap; ``"false blocked"`` the other way; None when they do not differ or disagree),
    ``as_expected`` (that error is the more frequent one) and ``same_scanner_height``; return
    the counts of ``as_expected`` and the mean accuracy drop (B's own cross-validated accuracy
    - A's model's on B's episodes) for equal and for different scanner heights."""
    for row in rows:
        a, b = entries[row["model_body"]], entries[row["data_body"]]
        kinds = set()
        for key in SAMPLER_QUANTITIES[row["sampler"]]:
            x, y = a["critical"][key]["actual"], b["critical"][key]["actual"]
            if x is not None and y is not None and _resolved(x - y, resolution[key]):
                kinds.add(
                    "false afforded" if (x < y) == (SIDES[key] == "above") else "false blocked"
                )
        row["expected"] = kinds.pop() if len(kinds) == 1 else None
        more = row["false_afforded"] > row["false_blocked"]
        less = row["false_afforded"] < row["false_blocked"]
        row["as_expected"] = None
        if row["expected"] is not None:
            row["as_expected"] = more if row["expected"] == "false afforded" else less
        heights = (a["dimensions"]["scanner_height_m"], b["dimensions"]["scanner_height_m"])
        row["same_scanner_height"] = abs(heights[0] - heights[1]) < 1e-9
        row["accuracy_drop"] = row["own_cv_accuracy"] - row["mean"]["accuracy"]
    drops = {
        f"mean_drop_{k}_scanner_height": [
            r["accuracy_drop"] for r in rows if r["same_scanner_height"] == same
        ]
        for k, same in (("same", True), ("other", False))
    }
    summary = {k: float(np.mean(v)) if v else None for k, v in drops.items()}
    for value in (True, False):
        summary[f"as_expected_{str(value).lower()}"] = sum(r["as_expected"] is value for r in rows)
    return summary


def headline_values(entries: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The headline rows (``name``, ``unit``, ``ours``): per body its drive-under height and
    aperture as ratios to its height and width; the taller/default ratio of the actual
    drive-under heights and the wider/default ratio of the actual apertures."""
    rows = []
    shown = {"drive_under_height": "drive-under height", "aperture": "aperture"}
    for name, e in entries.items():
        for key, dim, text in (
            ("drive_under_height", "height_m", "height"),
            ("aperture", "width_m", "width"),
        ):
            value = e["ratios"][key][dim]["actual"]
            rows.append({"name": f"{name}: {shown[key]} / body {text}", "unit": "", "ours": value})
    for body, key in (("taller", "drive_under_height"), ("wider", "aperture")):
        x, y = (
            entries[n]["critical"][key]["actual"] if n in entries else None
            for n in (body, "default")
        )
        value = None if x is None or not y else x / y
        rows.append({"name": f"{body} / default: actual {shown[key]}", "unit": "", "ours": value})
    return rows


# -- the report's text ----------------------------------------------------------------------------
def _v(value: Any, unit: str = "", digits: int = 3) -> str:
    if value is None:
        return "-"
    texts = {"%": f"{100 * value:.1f} %", "m": f"{100 * value:.{max(digits - 2, 0)}f} cm"}
    return texts.get(unit, f"{value:.1f} deg" if unit == "deg" else f"{value:.{digits}g}")


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(r) + " |" for r in rows]


def _bodies_lines(entries: Sequence[Mapping[str, Any]]) -> list[str]:
    header = "body, height, width, length, wheel r, clearance, scanner, mass, torque/wheel, "
    header += "push/weight, approach angle"
    rows = []
    for e in entries:
        d, r = e["dimensions"], e["robot"]
        sizes = [d["height_m"], d["width_m"], d["length_m"], r["wheel_radius_m"]]
        sizes += [r["ground_clearance_m"], r["scanner_height_m"]]
        rows.append(
            [e["name"], *(_v(v, "m", 4) for v in sizes), f"{r['total_mass_kg']:.1f} kg"]
            + [f"{r['wheel_torque_limit_n_m']:.2f} N m", f"{d['push_to_weight']:.2f}"]
            + [_v(d["approach_angle_deg"], "deg")]
        )
    return _table(header.split(", "), rows)


def _checks_lines(entries: Sequence[Mapping[str, Any]]) -> list[str]:
    header = "body, behaviours succeeded (empty scene), largest tilt, floor returns ahead, "
    header += "nearest floor ahead of the front, farthest (to 1 m)"
    rows = []
    for e in entries:
        c = e["checks"]
        done = sum(b["success"] for b in c["behaviours"])
        tilt = max(b["max_tilt_deg"] for b in c["behaviours"])
        near, far = c["nearest_floor_ahead_m"], c["farthest_floor_ahead_m"]
        rows.append([e["name"], f"{done} / {len(c['behaviours'])}", _v(tilt, "deg")])
        rows[-1] += [str(c["floor_returns_ahead"]), _v(near, "m"), _v(far, "m")]
    return _table(header.split(", "), rows)


def _accuracy_lines(entries: Sequence[Mapping[str, Any]]) -> list[str]:
    header = "body, sampler, episodes, mean accuracy, balanced, baseline, go-forward accuracy"
    rows = []
    for e in entries:
        for sampler, acc in e["accuracy"].items():
            forward = next((b for b in acc["behaviours"] if b["name"] == "turn+0"), {})
            m = acc["mean"]
            scores = [m["accuracy"], m["balanced_accuracy"], m["baseline"], forward.get("accuracy")]
            rows.append([e["name"], sampler, str(e["episodes"]), *(_v(v, "%") for v in scores)])
    return _table(header.split(", "), rows)


def _critical_lines(entries: Sequence[Mapping[str, Any]]) -> list[str]:
    header = "body, quantity, actual, predicted, body dimension, actual / dimension, "
    header += "predicted / dimension"
    rows = []
    for e in entries:
        for key, label, unit, _side in QUANTITIES:
            value = e["critical"][key]
            for d in RATIO_TO[key]:
                ratio = e["ratios"][key][d]
                size = _v(e["dimensions"][d], "deg" if d.endswith("_deg") else "m")
                rows.append([e["name"], label, _v(value["actual"], unit)])
                rows[-1] += [_v(value["predicted"], unit), f"{DIMENSION_TEXT[d]}: {size}"]
                rows[-1] += [_v(ratio["actual"]), _v(ratio["predicted"])]
    return _table(header.split(", "), rows)


def _scaling_lines(found: Mapping[str, Any]) -> list[str]:
    lines = []
    for key, label, _unit, _side in QUANTITIES:
        s = found[key]
        spreads = "; ".join(f"{DIMENSION_TEXT[d]}: {_v(v)}" for d, v in s["ratio_spread"].items())
        verdict = "no ratio to a dimension that differs between the bodies is steadier"
        if s["best"]:
            verdict = f"it scales best with the {DIMENSION_TEXT[s['best']]}"
        lines.append(
            f"- {label} ({', '.join(s['bodies'])}): the value varies by {_v(s['value_spread'])} "
            f"(max - min over mean); its ratio to the {spreads}. So {verdict}."
        )
    return lines


def _cross_lines(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    header = "model of, scans of, quantity, actual (B), B's model, A's model, actual (A), "
    header += "error, A - B actual, carried over, direction, kind"
    keys = ("actual", "predicted_own", "predicted", "actual_model_body", "error")
    out = []
    for r in rows:
        u = UNITS[r["quantity"]]
        out.append([r["model_body"], r["scan_body"], r["quantity"]])
        out[-1] += [_v(r[k], u) for k in (*keys, "expected_error")]
        out[-1] += [_v(r["carried_over"], "", 2), r["direction"], r["error_kind"] or "-"]
    return _table(header.split(", "), out)


def _cross_accuracy_lines(
    rows: Sequence[Mapping[str, Any]], summary: Mapping[str, Any]
) -> list[str]:
    header = "model of, data of, sampler, mean accuracy, B's own (CV), go-forward, "
    header += "false afforded, false blocked, expected, as expected"
    keys = ("own_cv_accuracy", "go_forward_accuracy", "false_afforded", "false_blocked")
    out = [
        [r["model_body"], r["data_body"], r["sampler"], _v(r["mean"]["accuracy"], "%")]
        + [_v(r[k], "%") for k in keys]
        + [r["expected"] or "-", {True: "yes", False: "no"}.get(r["as_expected"], "-")]
        for r in rows
    ]
    return _table(header.split(", "), out) + [
        "",
        f"The expected error is the more frequent one in {summary['as_expected_true']} pairs, "
        f"not in {summary['as_expected_false']}. Mean accuracy drop from B's own models: "
        f"{_v(summary['mean_drop_same_scanner_height'], '%')} where the two scanners are at one "
        f"height, {_v(summary['mean_drop_other_scanner_height'], '%')} where they are not.",
    ]


def report_markdown(results: Mapping[str, Any], sizes: Mapping[str, Any]) -> str:
    """The body of the report (the runner adds the title, headline and provenance)."""
    entries = results["bodies"]
    nonmonotone = [
        f"{e['name']} {kind} {r['behaviour']} at {r['orientation_deg']:+g} deg "
        f"(outcomes `{r['actual_outcomes']}`)"
        for e in entries
        for kind, key in (("ramp", "critical_slopes"), ("gap", "critical_widths"))
        for r in e[key]
        if not r["monotone"]
    ]
    parts = [
        "Each body explores the `hanging`, `ramp` and `gap` samplers and learns its own models "
        f"({sizes['n_relevant']} features, C = {sizes['C']:g}); its critical values come from "
        "the other experiments' sweeps run with it, predicted by its own model and by every "
        "other body's model on its scans.",
        "",
        "## The bodies",
        "",
        *_bodies_lines(entries),
        "",
        *(f"- **{name}**: {text}" for name, text in results["body_choices"].items()),
        "",
        "## Each body drives, turns and sees the floor",
        "",
        "Seven behaviours in an empty scene (seed 0); one noise-free scan from the settled "
        "start: returns on the floor (|z| < 1 cm) within the body's width, 1 m ahead of its front.",
        "",
        *_checks_lines(entries),
        "",
        "## Accuracy per body (5-fold cross-validation on its own exploration)",
        "",
        *_accuracy_lines(entries),
        "",
        "## Critical values per body",
        "",
        "Actual = the physics' critical value of the sweep (as in `body-size`, `ramps`, `gaps`), "
        "predicted = the body's own model on the scans of the same scenes; aperture / width is "
        "Warren & Whang's pass-through ratio. Resolutions: "
        + ", ".join(f"{k} {_v(v, UNITS[k])}" for k, v in results["resolution"].items())
        + ".",
        "",
        *_critical_lines(entries),
        "",
        "What each value scales with, measured across the bodies (the ratio to a dimension it "
        "scales with stays steady while the value changes; spreads are (max - min) / mean):",
        "",
        *_scaling_lines(results["scaling"]),
        "",
        "## Body A's model on body B's scans",
        "",
        "B's physics and scans, A's prediction. `A - B actual`: the error of a model carrying "
        "A's affordance over whatever it sees; `carried over` = error / (A - B actual) (1: A's "
        "body carried over, 0: B's read off its scans); `direction`: the error has that sign; "
        "`kind`: optimistic = A's model affords what B cannot do. Directions: "
        + ", ".join(f"{k} {v}" for k, v in results["cross_body_directions"].items())
        + ".",
        "",
        *_cross_lines(results["cross_body"]),
        "",
        "A's models on B's whole explorations, beside B's own cross-validated accuracy; false "
        "afforded / blocked: go-forward predicted to succeed where it failed, and the reverse. "
        "The features are cells of the range image: a scanner at another height sees the same "
        "floor and boxes in other cells and at other ranges.",
        "",
        *_cross_accuracy_lines(
            results["cross_body_accuracy"], results["cross_body_accuracy_summary"]
        ),
        "",
        "## Choices",
        "",
        f"- episodes: the default body's datasets are the shared {sizes['episodes_default']} "
        f"per sampler; every other body explores {sizes['episodes_other']} per sampler. "
        + results["episodes_reason"],
        "- sweeps (steps in the sizes below): the slope and gap in the tables are turn+0's at "
        "orientation 0; every swept behaviour's row is in results.json.",
        "- outcomes not monotone in the swept value (kept, the first failure is the critical "
        "value): " + ("; ".join(nonmonotone) if nonmonotone else "none") + ".",
        "",
        "![critical values per body, and each body's model on each body's scans](bodies.png)",
    ]
    return "\n".join(parts)


# -- the figure ---------------------------------------------------------------------------------
def bodies_figure(results: Mapping[str, Any]) -> Figure:
    """Per quantity (columns): above, each body's actual value and its own model's prediction;
    below, a matrix of errors (predicted - actual), rows = whose model, columns = whose scans
    (the diagonal: the body's own model)."""
    from matplotlib.figure import Figure

    entries = results["bodies"]
    names = [e["name"] for e in entries]
    own = {e["name"]: e["critical"] for e in entries}
    cells = {(r["model_body"], r["scan_body"], r["quantity"]): r for r in results["cross_body"]}
    figure = Figure(figsize=(13.0, 6.0))
    x = np.arange(len(names))
    for q, (key, label, unit, _side) in enumerate(QUANTITIES):
        shown = "cm" if unit == "m" else unit
        ax = figure.add_subplot(2, len(QUANTITIES), q + 1)
        top = 1.0
        for k, (which, colour) in enumerate((("actual", "tab:blue"), ("predicted", "tab:orange"))):
            heights = [_scaled(own[n][key][which], unit) for n in names]
            ax.bar(x + (k - 0.5) * 0.4, heights, width=0.4, color=colour, label=which)
            top = float(np.nanmax([top, *heights]))
        ax.set_xticks(x, names, fontsize=7)
        ax.set_title(f"{label} ({shown})", fontsize=7)
        ax.set_ylim(0, 1.3 * top)  # room for the legend
        ax.legend(fontsize=6, loc="upper left", ncol=2)
        ax = figure.add_subplot(2, len(QUANTITIES), len(QUANTITIES) + q + 1)
        grid = np.full((len(names), len(names)), np.nan)
        for (i, a), (j, b) in ((ia, jb) for ia in enumerate(names) for jb in enumerate(names)):
            mine = _difference(own[b][key]["predicted"], own[b][key]["actual"])
            grid[i, j] = _scaled(mine if a == b else cells[(a, b, key)]["error"], unit)
        top = float(np.nanmax(np.abs(grid))) if np.isfinite(grid).any() else 0.0
        ax.imshow(grid, cmap="coolwarm", vmin=-(top or 1.0), vmax=top or 1.0)
        for (i, j), value in np.ndenumerate(grid):
            text = "-" if np.isnan(value) else f"{value:+.1f}"
            ax.text(j, i, text, ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(names)), names, fontsize=7)
        ax.set_yticks(range(len(names)), names, fontsize=7)
        ax.set_xlabel("scans of", fontsize=7)
        ax.set_ylabel("model of", fontsize=7)
        ax.set_title(f"error ({shown}): model x scans", fontsize=7)
    figure.tight_layout()
    return figure


def _scaled(value: float | None, unit: str) -> float:
    return np.nan if value is None else (100.0 if unit == "m" else 1.0) * value


def save_figures(folder: Path, results: Mapping[str, Any]) -> list[str]:
    """Write ``bodies.png`` (:func:`bodies_figure`) into ``folder``; the names written
    (:data:`FIGURES`)."""
    (name,) = FIGURES
    atomic_savefig(Path(folder) / name, bodies_figure(results), dpi=120)
    return list(FIGURES)
