"""A summary of an exploration dataset: episodes, class balance, a picture of a few episodes."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from afford.data.dataset import Dataset, open_dataset


def _size_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def summarise(ds: Dataset) -> dict[str, Any]:
    """Episodes done, class balance per behaviour and the run's metadata, as plain JSON data."""
    done = ds.done
    outcomes = ds.outcomes[done]
    balance = {}
    for i, name in enumerate(ds.behaviour_names):
        success = int((outcomes[:, i] == 1).sum())
        fail = int((outcomes[:, i] == 0).sum())
        total = success + fail
        balance[name] = {
            "success": success,
            "fail": fail,
            "success_rate": round(success / total, 4) if total else None,
        }
    attrs = ds.attrs
    return {
        "path": str(ds.path),
        "dataset_id": attrs["dataset_id"],
        "sampler": attrs["sampler"],
        "params": attrs["params"],
        "seed": attrs["seed"],
        "episodes": ds.n_episodes,
        "done": int(done.sum()),
        "complete": bool(done.all()),
        "block_size": attrs["block_size"],
        "class_balance": balance,
        "range_image_dtype": attrs["range_image_dtype"],
        "size_bytes": _size_bytes(ds.path),
        "created": attrs["created"],
        "versions": attrs["versions"],
    }


def figure(ds: Dataset, *, n_images: int = 6) -> Any:
    """A few range images (evenly spread over the done episodes) with their outcomes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    episodes = np.flatnonzero(ds.done)
    if len(episodes) > n_images:
        episodes = episodes[np.linspace(0, len(episodes) - 1, n_images).round().astype(int)]
    count = max(len(episodes), 1)
    fig = Figure(figsize=(2.6 * count, 3.6), layout="constrained")
    grid = fig.add_gridspec(2, count, height_ratios=[8, 1])
    max_range = float(ds.attrs["scanner"].get("max_range_m", 8.0))
    names = ds.behaviour_names
    # Behaviours named by their turn ("turn+20", positive = left) are drawn from the left turn
    # to the right one, so that the strip reads like the image (its left = the robot's left).
    turns = [re.fullmatch(r"turn([+-]\d+)", n) for n in names]
    order = np.arange(len(names))
    if all(turns):
        order = np.argsort([-int(t.group(1)) for t in turns], kind="stable")
    colours = np.array([[0.85, 0.25, 0.2], [0.2, 0.65, 0.3]])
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
        strip.imshow(colours[np.clip(outcome, 0, 1)][None, :, :], aspect="auto")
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


def info(
    path: str | os.PathLike, *, png: str | os.PathLike | None = None, overwrite: bool = False
) -> dict[str, Any]:
    """Summarise the dataset at ``path``; optionally save a picture of a few episodes.

    Parameters
    ----------
    path : path
        An exploration dataset.
    png : path, optional
        Where to save the picture (refused if it exists, unless ``overwrite``).
    overwrite : bool
        Replace an existing ``png``.

    Returns
    -------
    dict
        See :func:`summarise`; with ``png`` set, also ``"png"``: its path.
    """
    from afford._files import atomic_savefig, check_writable

    ds = open_dataset(path)
    summary = summarise(ds)
    if png is not None:
        target = check_writable(png, overwrite=overwrite, field="--png")
        atomic_savefig(target, figure(ds), dpi=110)
        summary["png"] = str(target)
    return summary


def _balance_lines(rates: dict[str, Any]) -> list[str]:
    lines = []
    for name, value in rates.items():
        if isinstance(value, dict):
            rate = value["success_rate"]
            counts = f"  ({value['success']} success / {value['fail']} fail)"
        else:
            rate, counts = value, ""
        shown = "   n/a" if rate is None else f"{100 * rate:5.1f}%"
        lines.append(f"  {name:>8}: {shown} success{counts}")
    return lines


def render_explore(summary: dict[str, Any]) -> str:
    """The summary of :func:`afford.data.explore` as text for people."""
    head = (
        f"{summary['path']}: {summary['done']}/{summary['episodes']} episodes done "
        f"({summary['episodes_run']} run now in {summary['wall_time_s']:.1f} s, "
        f"{summary['episodes_per_s'] or 0:.2f} episodes/s, {summary['backend']} x "
        f"{summary['workers']}); dataset {summary['dataset_id']}"
    )
    return "\n".join([head, *_balance_lines(summary["success_rate"])])


def render_info(summary: dict[str, Any]) -> str:
    """The summary of :func:`info` as text for people."""
    lines = [
        f"{summary['path']}: afford exploration dataset {summary['dataset_id']}",
        f"  sampler {summary['sampler']}, seed {summary['seed']}, created {summary['created']}",
        f"  episodes: {summary['done']}/{summary['episodes']} done"
        + ("" if summary["complete"] else " (incomplete: continue with --resume)"),
        f"  size on disk: {summary['size_bytes'] / 1e6:.1f} MB",
        "  class balance:",
        *["  " + line for line in _balance_lines(summary["class_balance"])],
    ]
    if "png" in summary:
        lines.append(f"  picture: {summary['png']}")
    return "\n".join(lines)
