"""The picture of a prediction: the range image with each behaviour's heading marked.

Drawn with matplotlib's object API (``matplotlib.figure.Figure``) and saved with
:func:`afford._files.atomic_savefig`: pyplot is never imported and the process's backend is
never switched, so a notebook's figures keep showing.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import atomic_savefig
from afford.geometry import ScannerSpec, angles_deg

__all__ = ["prediction_figure", "save_prediction_figure", "heading_columns"]


def heading_columns(
    rotations_deg: Sequence[float], n_cols: int, scanner: ScannerSpec
) -> np.ndarray:
    """The image column (fractional) that each behaviour heading looks along.

    Heading ``psi`` (left positive) is the scan-plane angle ``alpha = 90 + psi``; columns run
    from ``alpha`` near 180 (left) to near 0 (right), so the interpolation runs on the reversed
    axis.

    Parameters
    ----------
    rotations_deg : sequence of float
        Headings in degrees, left positive.
    n_cols : int
        Columns of the image.
    scanner : ScannerSpec

    Returns
    -------
    (len(rotations_deg),) float64
    """
    alpha, _ = angles_deg(scanner)
    if alpha.size != n_cols:
        alpha = scanner.alpha_span_deg - (np.arange(n_cols) + 0.5) * (
            scanner.alpha_span_deg / n_cols
        )
    columns = np.arange(n_cols)[::-1]
    return np.array([float(np.interp(90.0 + r, alpha[::-1], columns)) for r in rotations_deg])


def prediction_figure(
    image: np.ndarray,
    behaviours: Sequence[dict[str, Any]],
    scanner: ScannerSpec | None = None,
    *,
    coverage: np.ndarray | None = None,
) -> Any:
    """The range image with each behaviour's heading as a vertical line.

    Parameters
    ----------
    image : (H, W) float
        The down-scaled range image, metres.
    behaviours : sequence of dict
        :func:`afford.learning.predict`'s rows: ``rotation_deg`` (None: not drawn) and
        ``afforded`` (green), not (red) or unknown (None: grey; the sensor did not see what
        the behaviour's features read).
    scanner : ScannerSpec, optional
        The scanner of the image (the paper's by default).
    coverage : (H, W) bool, optional
        The pixels the sensor saw; the others are shown blank (white).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    scanner = scanner or ScannerSpec()
    figure = Figure(figsize=(6, 6))
    axis = figure.add_subplot()
    shown_image = np.asarray(image, dtype=float)
    if coverage is not None:
        shown_image = np.ma.masked_array(shown_image, mask=~np.asarray(coverage, dtype=bool))
    shown = axis.imshow(shown_image, cmap="viridis")
    figure.colorbar(shown, ax=axis, label="range (m)", fraction=0.046)
    rows = [row for row in behaviours if row.get("rotation_deg") is not None]
    columns = heading_columns([row["rotation_deg"] for row in rows], image.shape[1], scanner)
    for row, column in zip(rows, columns, strict=True):
        afforded = row["afforded"]
        colour = "0.6" if afforded is None else ("limegreen" if afforded else "red")
        axis.axvline(column, color=colour, linewidth=2)
        axis.text(
            column,
            image.shape[0] + 4,
            f"{row['rotation_deg']:+.0f}",
            color=colour,
            ha="center",
            va="top",
            fontsize=8,
        )
    axis.set_title(
        "afforded (green) / not (red) / unknown (grey), per behaviour heading (deg, left +)",
        fontsize=10,
    )
    axis.set_xticks([])
    axis.set_yticks([])
    return figure


def save_prediction_figure(
    path: str | os.PathLike,
    image: np.ndarray,
    behaviours: Sequence[dict[str, Any]],
    scanner: ScannerSpec | None = None,
    *,
    coverage: np.ndarray | None = None,
) -> Path:
    """Write :func:`prediction_figure` to ``path`` (PNG by its suffix), atomically."""
    figure = prediction_figure(image, behaviours, scanner, coverage=coverage)
    return atomic_savefig(path, figure, dpi=100, bbox_inches="tight")
