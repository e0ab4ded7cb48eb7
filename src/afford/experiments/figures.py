"""Figures shared by the demo and the experiments: relevance maps (Figure 8), accuracy bars."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import atomic_savefig


def relevance_maps(model: Any, *, selected_only: bool = True) -> np.ndarray:
    """Per behaviour, the ReliefF relevance drawn back onto the image (paper Figure 8).

    Each feature's relevance (clipped at 0) is spread evenly over the pixels of the grid cell it
    describes; overlapping layers add up.

    Parameters
    ----------
    model : afford.learning.AffordanceModel
        A fitted model.
    selected_only : bool
        Count only each behaviour's selected features (otherwise all of them).

    Returns
    -------
    ndarray, shape (7, rows, cols), float64
        Relevance density per pixel, each behaviour's map scaled to a maximum of 1 (0 if empty).
    """
    from afford.config import from_dict
    from afford.perception import FeatureConfig, feature_table

    config_dict = model.metadata_.get("feature_config") if hasattr(model, "metadata_") else None
    config = from_dict(FeatureConfig, config_dict) if config_dict else FeatureConfig()
    table = feature_table(config)
    rows, cols = config.image_shape
    maps = np.zeros((len(model.behaviours_), rows, cols))
    for b, behaviour in enumerate(model.behaviours_):
        weights = np.clip(np.asarray(behaviour.relevance, dtype=float), 0.0, None)
        if selected_only:
            keep = np.zeros(weights.shape, bool)
            keep[np.asarray(behaviour.selected, dtype=int)] = True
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


def save_relevance_figure(
    model: Any, path: str | os.PathLike, names: Sequence[str] | None = None
) -> Path:
    """The seven relevance maps side by side, darker = more relevant (Figure 8)."""
    from matplotlib.figure import Figure

    maps = relevance_maps(model)
    names = list(names or model.metadata_.get("behaviour_names", []))
    figure = Figure(figsize=(2.1 * len(maps), 2.6))
    for b, relevance in enumerate(maps):
        ax = figure.add_subplot(1, len(maps), b + 1)
        ax.imshow(relevance, cmap="Greys", vmin=0, vmax=1, interpolation="nearest")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(names[b] if b < len(names) else f"behaviour {b}", fontsize=9)
    figure.suptitle("Where the selected features look (darker = more relevant)", fontsize=10)
    figure.tight_layout()
    return atomic_savefig(path, figure, dpi=110)


def save_accuracy_figure(
    rows: Sequence[dict[str, Any]], path: str | os.PathLike, *, title: str
) -> Path:
    """Bars per behaviour: accuracy, balanced accuracy and the majority-class baseline."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 3.6))
    ax = figure.add_subplot()
    x = np.arange(len(rows))
    series = (
        ("accuracy", "accuracy", "tab:blue"),
        ("balanced_accuracy", "balanced accuracy", "tab:orange"),
        ("baseline", "majority baseline", "lightgrey"),
    )
    for k, (key, label, colour) in enumerate(series):
        values = [np.nan if r.get(key) is None else 100 * r[key] for r in rows]
        ax.bar(x + (k - 1) * 0.27, values, width=0.27, label=label, color=colour)
    ax.set_xticks(x, [r.get("name", str(i)) for i, r in enumerate(rows)], fontsize=8)
    ax.set_ylim(0, 100)
    ax.set_ylabel("%")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(axis="y", lw=0.3)
    figure.tight_layout()
    return atomic_savefig(path, figure, dpi=120)
