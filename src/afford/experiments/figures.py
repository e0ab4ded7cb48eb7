"""Figures shared by the demo and the experiments: relevance maps (Figure 8), accuracy bars."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from afford._files import atomic_savefig

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def relevance_maps(model: Any, *, selected_only: bool = True) -> np.ndarray:
    """Per behaviour, the ReliefF relevance drawn back onto the image (paper Figure 8).

    Each feature's relevance (clipped at 0) is spread evenly over the pixels of the grid cell it
    describes; overlapping layers add up.

    Parameters
    ----------
    model : afford.learning.AffordanceModel
        A fitted model (its ``relevance_``, ``selected_features_`` and feature config).
    selected_only : bool
        Count only each behaviour's selected features (otherwise all of them).

    Returns
    -------
    ndarray, shape (k, rows, cols), float64
        Relevance density per pixel, each behaviour's map scaled to a maximum of 1 (0 if empty).
    """
    from afford.perception import FeatureConfig, feature_table

    config = model.perception_configs()[0] or FeatureConfig()
    table = feature_table(config)
    rows, cols = config.image_shape
    relevance = np.clip(np.asarray(model.relevance_, dtype=float), 0.0, None)
    maps = np.zeros((len(relevance), rows, cols))
    for b, (weights, selected) in enumerate(zip(relevance, model.selected_features_, strict=True)):
        if selected_only:
            keep = np.zeros(weights.shape, bool)
            keep[np.asarray(selected, dtype=int)] = True
            weights = np.where(keep, weights, 0.0)
        for index in np.flatnonzero(weights):
            rec = table[index]
            r0, r1, c0, c1 = int(rec["row0"]), int(rec["row1"]), int(rec["col0"]), int(rec["col1"])
            area = max(1, (r1 - r0) * (c1 - c0))
            maps[b, r0:r1, c0:c1] += weights[index] / area
        peak = maps[b].max()
        if peak > 0:
            maps[b] /= peak
    return maps


def relevance_figure(model: Any, names: Sequence[str] | None = None) -> Figure:
    """The relevance maps side by side, darker = more relevant (Figure 8).

    Parameters
    ----------
    model : afford.learning.AffordanceModel
    names : sequence of str, optional
        The behaviours' names (default ``behaviour 0``, ...), as titles.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per behaviour, showing its :func:`relevance_maps` map.
    """
    from matplotlib.figure import Figure

    maps = relevance_maps(model)
    names = list(names or [])
    figure = Figure(figsize=(2.1 * len(maps), 2.6))
    for b, relevance in enumerate(maps):
        ax = figure.add_subplot(1, len(maps), b + 1)
        ax.imshow(relevance, cmap="Greys", vmin=0, vmax=1, interpolation="nearest")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(names[b] if b < len(names) else f"behaviour {b}", fontsize=9)
    figure.suptitle("Where the selected features look (darker = more relevant)", fontsize=10)
    figure.tight_layout()
    return figure


def save_relevance_figure(
    model: Any, path: str | os.PathLike, names: Sequence[str] | None = None
) -> Path:
    """Save :func:`relevance_figure` at ``path`` (PNG, 110 dpi), atomically."""
    return atomic_savefig(path, relevance_figure(model, names), dpi=110)


#: The bars of :func:`accuracy_figure`: result key, legend label, colour.
ACCURACY_SERIES = (
    ("accuracy", "accuracy", "tab:blue"),
    ("balanced_accuracy", "balanced accuracy", "tab:orange"),
    ("baseline", "majority baseline", "lightgrey"),
)


def accuracy_figure(rows: Sequence[dict[str, Any]], *, title: str) -> Figure:
    """Bars per behaviour: accuracy, balanced accuracy and the majority-class baseline.

    Parameters
    ----------
    rows : sequence of dict
        Per behaviour ``name`` and the scores of :data:`ACCURACY_SERIES` (fractions; None is
        drawn as no bar).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
        One axes; its bar containers are :data:`ACCURACY_SERIES` in order, heights in %.
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 3.6))
    ax = figure.add_subplot()
    x = np.arange(len(rows))
    for k, (key, label, colour) in enumerate(ACCURACY_SERIES):
        values = [np.nan if r.get(key) is None else 100 * r[key] for r in rows]
        ax.bar(x + (k - 1) * 0.27, values, width=0.27, label=label, color=colour)
    ax.set_xticks(x, [r.get("name", str(i)) for i, r in enumerate(rows)], fontsize=8)
    ax.set_ylim(0, 100)
    ax.set_ylabel("%")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(axis="y", lw=0.3)
    figure.tight_layout()
    return figure


def save_accuracy_figure(
    rows: Sequence[dict[str, Any]], path: str | os.PathLike, *, title: str
) -> Path:
    """Save :func:`accuracy_figure` at ``path`` (PNG, 120 dpi), atomically."""
    return atomic_savefig(path, accuracy_figure(rows, title=title), dpi=120)
