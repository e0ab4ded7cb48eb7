"""The picture of an exploration dataset: a few range images, each with its outcomes.

Drawn with matplotlib's object API (no pyplot): the caller saves the figure
(``afford._files.atomic_savefig``) or shows it.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from afford.io.datasets import Dataset

__all__ = ["OUTCOME_COLOURS", "dataset_figure", "outcome_order", "shown_episodes"]

#: RGB of a failed (row 0) and a successful (row 1) behaviour in the outcome strips.
OUTCOME_COLOURS = np.array([[0.85, 0.25, 0.2], [0.2, 0.65, 0.3]])


def shown_episodes(done: np.ndarray, n_images: int) -> np.ndarray:
    """Up to ``n_images`` done episodes, evenly spread over them; shape (<= n_images,), int."""
    episodes = np.flatnonzero(done)
    if len(episodes) > n_images:
        episodes = episodes[np.linspace(0, len(episodes) - 1, n_images).round().astype(int)]
    return episodes


def outcome_order(names: list[str]) -> np.ndarray:
    """The order in which the behaviours are drawn along a strip; shape (n_behaviours,), int.

    Behaviours named by their turn (``"turn+20"``, positive = left) are drawn from the left turn
    to the right one, so that the strip reads like the image (its left = the robot's left);
    other names keep their order.
    """
    turns = [re.fullmatch(r"turn([+-]\d+)", n) for n in names]
    if names and all(turns):
        return np.argsort([-int(t.group(1)) for t in turns], kind="stable")
    return np.arange(len(names))


def dataset_figure(ds: Dataset, *, n_images: int = 6) -> Any:
    """A few range images (evenly spread over the done episodes) with their outcomes.

    Parameters
    ----------
    ds : afford.io.datasets.Dataset
    n_images : int
        At most this many episodes (:func:`shown_episodes`).

    Returns
    -------
    matplotlib.figure.Figure
        Per episode, its range image (metres, 0 to ``max_range_m``) above a strip of its
        outcomes (:data:`OUTCOME_COLOURS`, in :func:`outcome_order`); a colour bar.
    """
    from matplotlib.figure import Figure

    episodes = shown_episodes(ds.done, n_images)
    count = max(len(episodes), 1)
    fig = Figure(figsize=(2.6 * count, 3.6), layout="constrained")
    grid = fig.add_gridspec(2, count, height_ratios=[8, 1])
    max_range = float(ds.attrs["scanner"].get("max_range_m", 8.0))
    names = ds.behaviour_names
    order = outcome_order(names)
    image_artist = None
    for column, k in enumerate(episodes):
        ax = fig.add_subplot(grid[0, column])
        image = np.asarray(ds.range_images[int(k)], dtype=np.float32)
        image_artist = ax.imshow(image, cmap="viridis", vmin=0.0, vmax=max_range)
        ax.set_title(f"episode {int(k)}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        strip = fig.add_subplot(grid[1, column])
        outcome = ds.outcomes[int(k)][order]
        strip.imshow(OUTCOME_COLOURS[np.clip(outcome, 0, 1)][None, :, :], aspect="auto")
        for edge in range(1, len(names)):
            strip.axvline(edge - 0.5, color="white", linewidth=1.5)
        strip.set_xticks(range(len(names)), [names[i] for i in order], fontsize=6, rotation=90)
        strip.set_yticks([])
    if image_artist is None:
        ax = fig.add_subplot(grid[0, 0])
        ax.text(0.5, 0.5, "no episode done yet", ha="center", va="center")
        ax.set_axis_off()
    else:
        fig.colorbar(image_artist, ax=fig.axes[0::2], shrink=0.8, label="range (m)")
    fig.suptitle(
        f"{ds.attrs['sampler']} (seed {ds.attrs['seed']}): outcomes green = success, red = fail",
        fontsize=9,
    )
    return fig
