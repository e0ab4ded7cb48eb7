"""The ``economy`` experiment's Figure 8 (relevance per grid cell), its accuracy-against-n
figure and its report; :mod:`afford.experiments.economy` measures (and imports this module,
never the reverse).

Figure 8's value of a grid cell is the **sum** of the (non-negative) ReliefF weights of the
cell's features that the behaviour's model selected (its top ``n_relevant``): a cell the model
does not read is white, as in the paper's "grid squares that include relevant features".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from afford.experiments.formatting import percent
from afford.perception.layout import GROUPS, FeatureConfig, feature_table, grid_layout

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "cell_relevance",
    "cells_from_rows",
    "fine_relevance",
    "band_shares",
    "relevance_rows",
    "relevance_figure",
    "curve_figure",
    "markdown",
]


def cell_relevance(
    relevance: np.ndarray, selected: Sequence[np.ndarray], feature_config: FeatureConfig
) -> np.ndarray:
    """Figure 8's value of each grid cell: the sum of the (non-negative) ReliefF weights of its
    features that the behaviour's model selected.

    Returns
    -------
    (k, n_cells) float64
        Cells layer-major (``feature_table``'s ``cell``).
    """
    cells = feature_table(feature_config)["cell"]
    out = np.zeros((len(selected), feature_config.n_cells))
    for b, (weights, chosen) in enumerate(zip(np.asarray(relevance), selected, strict=True)):
        chosen = np.asarray(chosen, dtype=np.int64)
        out[b] = np.bincount(
            cells[chosen],
            weights=np.clip(weights[chosen], 0.0, None),
            minlength=feature_config.n_cells,
        )
    return out


def cells_from_rows(
    rows: Sequence[Mapping[str, Any]], names: Sequence[str], n_cells: int
) -> np.ndarray:
    """:func:`cell_relevance` back from the results' ``cell_relevance`` rows (JSON floats are
    exact, so the figure drawn from them is the one drawn from the model).

    Parameters
    ----------
    rows : sequence of mapping
        ``behaviour``, ``cell``, ``relevance`` (:func:`relevance_rows`).
    names : sequence of str
        The behaviours, in the array's order.
    n_cells : int
        The layout's cells (``FeatureConfig.n_cells``).

    Returns
    -------
    (k, n_cells) float64
    """
    index = {name: b for b, name in enumerate(names)}
    cells = np.zeros((len(names), int(n_cells)))
    for row in rows:
        cells[index[row["behaviour"]], int(row["cell"])] = float(row["relevance"])
    return cells


def fine_relevance(cells: np.ndarray, feature_config: FeatureConfig) -> np.ndarray:
    """Cell relevance drawn on the fine grid: each cell's value spread evenly over the 1, 2 or
    4 fine cells it covers, overlapping layers added up.

    Parameters
    ----------
    cells : (k, n_cells) float
        :func:`cell_relevance`.

    Returns
    -------
    (k, n_fine, n_fine) float64
        Rows top to bottom, columns from the robot's left to its right (the image's order).
    """
    grid = grid_layout(feature_config)
    n_fine = feature_config.n_fine
    out = np.zeros((cells.shape[0], n_fine, n_fine))
    for c, (r0, r1, c0, c1) in enumerate(grid.cell_fine):
        out[:, r0:r1, c0:c1] += (cells[:, c] / ((r1 - r0) * (c1 - c0)))[:, None, None]
    return out


def band_shares(fine: np.ndarray, feature_config: FeatureConfig) -> dict[str, np.ndarray]:
    """Shares of each behaviour's relevance in the grid's column and row bands.

    Returns
    -------
    dict
        ``columns`` and ``rows``: (k, grid_size), each row summing to 1 (0 where a behaviour
        has no relevance); column 0 is the robot's left, row 0 the top.
    """
    g = feature_config.grid_size
    step = feature_config.n_fine // g
    k = fine.shape[0]
    total = fine.sum(axis=(1, 2))
    scale = np.where(total > 0, total, 1.0)[:, None]
    columns = fine.sum(axis=1).reshape(k, g, step).sum(axis=2) / scale
    rows = fine.sum(axis=2).reshape(k, g, step).sum(axis=2) / scale
    return {"columns": columns, "rows": rows}


def relevance_rows(
    cells: np.ndarray,
    fine: np.ndarray,
    names: Sequence[str],
    angles: Mapping[str, float],
    feature_config: FeatureConfig,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The results rows of Figure 8: per behaviour and cell its relevance, and per behaviour
    the shares in the column and row bands (5.3.1's observations as numbers).

    Returns
    -------
    cell_rows : list of dict
        ``behaviour``, ``cell`` (layer-major number), ``relevance``.
    band_rows : list of dict
        ``behaviour``, ``angle_deg``, ``columns`` and ``rows`` (shares per band, left to right
        and top to bottom), ``top_and_bottom_rows``, ``left_columns`` (the two on the left),
        ``centre_column``, ``right_columns``.
    """
    bands = band_shares(fine, feature_config)
    columns, rows = bands["columns"], bands["rows"]
    cell_rows = [
        {"behaviour": name, "cell": c, "relevance": float(cells[b, c])}
        for b, name in enumerate(names)
        for c in range(cells.shape[1])
    ]
    band_rows = [
        {
            "behaviour": name,
            "angle_deg": angles.get(name),
            "columns": columns[b].tolist(),
            "rows": rows[b].tolist(),
            "top_and_bottom_rows": float(rows[b][[0, -1]].sum()),
            "left_columns": float(columns[b][:2].sum()),
            "centre_column": float(columns[b][feature_config.grid_size // 2]),
            "right_columns": float(columns[b][-2:].sum()),
        }
        for b, name in enumerate(names)
    ]
    return cell_rows, band_rows


def relevance_figure(
    fine: np.ndarray, names: Sequence[str], feature_config: FeatureConfig
) -> Figure:
    """Figure 8: one small heat map per behaviour, darker = more relevant.

    Parameters
    ----------
    fine : (k, n_fine, n_fine) float
        :func:`fine_relevance`; each map is scaled to its own maximum.
    names : sequence of str
    feature_config : FeatureConfig

    Returns
    -------
    matplotlib.figure.Figure
        One axes per behaviour, the image's pixel coordinates (column 0: the robot's left),
        the unshifted grid's cells outlined.
    """
    from matplotlib.figure import Figure

    grid = grid_layout(feature_config)
    rows, cols = feature_config.image_shape
    figure = Figure(figsize=(2.0 * len(fine), 2.7))
    for b, values in enumerate(fine):
        ax = figure.add_subplot(1, len(fine), b + 1)
        peak = values.max()
        ax.pcolormesh(
            grid.fine_col_edges,
            grid.fine_row_edges,
            values / peak if peak > 0 else values,
            cmap="Greys",
            vmin=0.0,
            vmax=1.0,
        )
        edges = np.linspace(0, 1, feature_config.grid_size + 1)
        for e in edges:
            ax.axhline(e * rows, color="tab:blue", lw=0.3)
            ax.axvline(e * cols, color="tab:blue", lw=0.3)
        ax.set_xlim(0, cols)
        ax.set_ylim(rows, 0)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(names[b], fontsize=9)
    figure.suptitle(
        "Relevance per grid cell: sum of the selected features' ReliefF weights "
        "(darker = more relevant; left of each map = the robot's left)",
        fontsize=9,
    )
    figure.tight_layout()
    return figure


def curve_figure(
    rows: Sequence[Mapping[str, Any]],
    smallest: Sequence[Mapping[str, Any]],
    *,
    paper_share: float,
) -> Figure:
    """Accuracy against the number of features per behaviour (log axis), the smallest ``n``
    within 1 point of each behaviour's best marked, and the paper's share of the features.

    Parameters
    ----------
    rows : sequence of mapping
        The results' ``accuracy_vs_n``.
    smallest : sequence of mapping
        The results' ``smallest_n_within_1pt``.
    paper_share : float
        The paper's largest share of the features that suffices (its 10 %).

    Returns
    -------
    matplotlib.figure.Figure
        One axes, one line per behaviour (accuracy in %).
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 4.2))
    ax = figure.add_subplot()
    length = max(r["n"] for r in rows)
    for pick in smallest:
        curve = [r for r in rows if r["behaviour"] == pick["behaviour"] and r["accuracy"]]
        if not curve:
            continue
        n = [r["n"] for r in curve]
        (line,) = ax.plot(
            n, [100 * r["accuracy"] for r in curve], "-o", ms=3, lw=1, label=pick["behaviour"]
        )
        ax.plot([pick["n"]], [100 * pick["accuracy"]], "*", ms=11, color=line.get_color())
    ax.axvline(
        paper_share * length,
        color="grey",
        ls=":",
        lw=1,
        label=f"paper: {100 * paper_share:.0f} % of the features",
    )
    ax.set_xscale("log", base=2)
    ticks = sorted({r["n"] for r in rows})
    ax.set_xticks(ticks, [str(n) for n in ticks], fontsize=7)
    ax.minorticks_off()
    ax.set_xlabel("n, the most relevant features (ReliefF, per fold)")
    ax.set_ylabel("cross-validated accuracy (%)")
    ax.set_title(
        "Accuracy against the number of features (star: smallest n within 1 point of the best)",
        fontsize=9,
    )
    ax.grid(lw=0.3)
    ax.legend(fontsize=7, ncol=2, loc="lower right")
    figure.tight_layout()
    return figure


def paper_numbers(vector_length: int) -> dict[str, Any]:
    """The paper's numbers the report sets ours beside (:mod:`afford.experiments.paper`)."""
    from afford.experiments.paper import (
        ECONOMY_MAX_FEATURE_SHARE,
        ECONOMY_TOP20_SHARES,
        TABLE4_GO_FORWARD,
    )

    return {
        "max_feature_share": ECONOMY_MAX_FEATURE_SHARE,
        "max_features": ECONOMY_MAX_FEATURE_SHARE * vector_length,
        "top20_shares_go_forward": dict(ECONOMY_TOP20_SHARES),
        "table4_go_forward": [
            {"rank": k, "type": t, "stat": s, "lo_deg": lo, "hi_deg": hi}
            for k, (t, s, lo, hi) in enumerate(TABLE4_GO_FORWARD, start=1)
        ],
    }


def _pct(value: float | None, digits: int = 1) -> str:
    return percent(value, digits)


def _feature_text(row: Mapping[str, Any]) -> str:
    """A distance statistic, or a bin's range in degrees."""
    if row["type"] == "distance":
        return str(row["stat"])
    return f"[{row['lo_deg']:g}, {row['hi_deg']:g})"


def _curve_lines(results: Mapping[str, Any], sizes: Mapping[str, Any]) -> list[str]:
    names, curve = results["behaviours"], results["accuracy_vs_n"]
    by = {(r["behaviour"], r["n"]): r for r in curve}
    lines = ["| n | " + " | ".join(names) + " |", "|---:|" + "---:|" * len(names)]
    for n in sizes["n_grid"]:
        lines.append(f"| {n} | " + " | ".join(_pct(by[(b, n)]["accuracy"]) for b in names) + " |")
    lines += [
        "",
        "| behaviour | smallest n within 1 point | share of the features | its accuracy | "
        "best n | best accuracy | majority baseline |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results["smallest_n_within_1pt"]:
        baseline = by[(r["behaviour"], sizes["n_grid"][0])]["baseline"]
        lines.append(
            f"| {r['behaviour']} | {r['n']} | {_pct(r['share'])} | {_pct(r['accuracy'])} | "
            f"{r['best_n']} | {_pct(r['best_accuracy'])} | {_pct(baseline)} |"
        )
    return lines


def _relevance_lines(results: Mapping[str, Any]) -> list[str]:
    top1 = {r["behaviour"]: r for r in results["top20"] if r["rank"] == 1}
    lines = [
        "| behaviour | top and bottom rows | two left columns | centre column | two right "
        "columns | most relevant feature |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for r in results["bands"]:
        best = top1.get(r["behaviour"])
        lines.append(
            f"| {r['behaviour']} | {_pct(r['top_and_bottom_rows'])} | "
            f"{_pct(r['left_columns'])} | {_pct(r['centre_column'])} | "
            f"{_pct(r['right_columns'])} | {'-' if best is None else '`' + best['name'] + '`'} |"
        )
    return lines


def _table4_lines(results: Mapping[str, Any]) -> list[str]:
    ours = [r for r in results["top20"] if r["behaviour"] == results["go_forward"]]
    paper = results["paper"]["table4_go_forward"]
    lines = [
        "| rank | type | feature | layer | row | column | ReliefF weight | paper: type | "
        "paper: feature |",
        "|---:|---|---|---:|---:|---:|---:|---|---|",
    ]
    for r, p in zip(ours, paper, strict=False):
        theirs = p["stat"] if p["type"] == "distance" else f"[{p['lo_deg']:g}, {p['hi_deg']:g}]"
        lines.append(
            f"| {r['rank']} | {r['type']} | {_feature_text(r)} | {r['layer']} | {r['row']} | "
            f"{r['col']} | {r['weight']:.4f} | {p['type']} | {theirs} |"
        )
    lines.append("")
    for name in results["behaviours"]:
        if name == results["go_forward"]:
            continue
        picked = [f"`{r['name']}`" for r in results["top20"] if r["behaviour"] == name][:5]
        lines.append(f"- {name}: {', '.join(picked) or '(one outcome only: no ranking)'}")
    return lines


def _shares_lines(results: Mapping[str, Any]) -> list[str]:
    lines = [
        "| behaviour | top | distance | theta (lateral shape) | phi (longitudinal shape) |",
        "|---|---:|---:|---:|---:|",
    ]
    for r in results["category_shares"]:
        lines.append(
            f"| {r['behaviour']} | {r['top']} | " + " | ".join(_pct(r[g]) for g in GROUPS) + " |"
        )
    base, paper = results["category_base"], results["paper"]["top20_shares_go_forward"]
    lines.append(
        f"| all features | {results['vector_length']} | "
        + " | ".join(_pct(base[g]) for g in GROUPS)
        + " |"
    )
    lines.append(
        f"| paper: {results['go_forward']} | 20 | "
        + " | ".join(_pct(paper[g], 0) for g in GROUPS)
        + " |"
    )
    return lines


def _agreement(results: Mapping[str, Any]) -> str:
    """Whether the curve's folds at the model's n reproduce ``clutter``'s accuracies."""
    clutter = {r["name"]: r["accuracy"] for r in results["clutter_accuracy"]}
    same = all(
        r["accuracy"] == clutter.get(r["behaviour"])
        or abs(r["accuracy"] - clutter[r["behaviour"]]) < 1e-12
        for r in results["at_model_n"]
        if r["accuracy"] is not None
    )
    return "yes, for every behaviour" if same else "NO (a bug: the folds or settings differ)"


def markdown(sizes: Mapping[str, Any], results: Mapping[str, Any]) -> str:
    """The body of the report, from ``results``' numbers."""
    e, paper = results["economy"], results["paper"]
    gf = results["go_forward"]
    gf_bands = next(r for r in results["bands"] if r["behaviour"] == gf)
    return "\n".join(
        [
            "## Accuracy against the number of features (5.3)",
            "",
            f"{sizes['cv']}-fold cross-validation on the {sizes['episodes']} clutter episodes of "
            f"`clutter` (the same folds), C = {sizes['C']:g}, the top n ReliefF features of "
            "each training part (ReliefF once per fold, its ranking serving every n). The "
            f"same folds at the model's n = {sizes['n_relevant']} give `clutter`'s accuracy: "
            f"{_agreement(results)}. The smallest n "
            f"within {100 * results['tolerance']:.0f} point of the best is what suffices. "
            "A test fold's accuracy moves in steps of one episode, so with few episodes the "
            "curve is noisy, and so is that n.",
            "",
            *_curve_lines(results, sizes),
            "",
            f"The paper: at most {_pct(paper['max_feature_share'], 0)} of the features "
            f"({paper['max_features']:.0f} of {results['vector_length']}) suffice. Here the "
            f"largest of the smallest n is {_pct(results['largest_share'])} of the features, "
            f"and {results['behaviours_within_paper_share']} behaviours need at most "
            f"{_pct(paper['max_feature_share'], 0)}; the smallest n averages "
            f"{results['mean_smallest_n']:.1f}.",
            "",
            "![accuracy against n](accuracy_vs_n.png)",
            "",
            "## Where the relevant features are (5.3.1)",
            "",
            "A cell's relevance is the **sum** of the ReliefF weights (ReliefF on all "
            "episodes) of its features that the behaviour's model selected (its top "
            f"{sizes['n_relevant']}); a half-cell of the drawing adds up the overlapping "
            "layers' cells over it, each spread evenly over its half-cells. The shares below "
            "are of each behaviour's total relevance, by the unshifted grid's rows and columns "
            "(left = the robot's left). The paper saw the bottom (the robot's body) and the "
            "top (above its height) irrelevant, go-forward's relevance in the centre and the "
            f"left turns' on the left. Here {gf} has {_pct(gf_bands['centre_column'])} in "
            "the centre column.",
            "",
            *_relevance_lines(results),
            "",
            "![relevance per grid cell](relevance.png)",
            "",
            f"## The 20 most relevant features of go-forward ({gf}, Table 4)",
            "",
            "Ranked by the learned model's ReliefF weights; the paper's grid positions are "
            "pictures, so only its types and bins stand beside ours. The top 5 of the other "
            "behaviours (all their top 20 are in `results.json`):",
            "",
            *_table4_lines(results),
            "",
            "## Feature categories among the most relevant (5.3.2)",
            "",
            *_shares_lines(results),
            "",
            "## The economy measured",
            "",
            f"The learned model reads {e['features_used']} of the {e['features_all']} features "
            f"(the union over the behaviours of each one's top {sizes['n_relevant']}, "
            f"{_pct(e['used_share'])}). `predict_image` computes only those: "
            f"{e['selected_ms']:.2f} ms per range image, against {e['all_ms']:.2f} ms to "
            f"compute all of them and predict ({e['speedup']:.1f} x); the feature extraction "
            f"alone takes {e['extract_used_ms']:.2f} ms against {e['extract_all_ms']:.2f} ms "
            f"(`predict_image` spends {e['predict_overhead_ms']:.2f} ms beyond its extraction). "
            "Both ways predicted the same for every image: "
            f"{'yes' if e['agree'] else 'NO'}. If each behaviour used only its smallest n "
            f"within 1 point, an image would need {e['curve_features']} features "
            f"({_pct(e['curve_share'])}), extracted in {e['extract_curve_ms']:.2f} ms. "
            f"Medians of {e['repeats']} passes over {e['images']} range images of the "
            "dataset, after a warm-up pass, on whatever machine ran this report (timings "
            "move with its load).",
        ]
    )
