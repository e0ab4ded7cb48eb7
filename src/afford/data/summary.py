"""A summary of an exploration dataset: episodes done, class balance, metadata, size on disk."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from afford.io.datasets import Dataset
from afford.jsondata import json_ready

__all__ = ["summarise_dataset"]


def _size_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def summarise_dataset(ds: Dataset) -> dict[str, Any]:
    """Episodes done, class balance per behaviour and the run's metadata, as plain JSON data.

    Parameters
    ----------
    ds : afford.io.datasets.Dataset
        An opened dataset (``afford.data.open_dataset``).

    Returns
    -------
    dict
        ``path``, ``dataset_id``, ``sampler``, ``params``, ``seed``, ``episodes``, ``done``,
        ``complete``, ``block_size``, ``class_balance`` (per behaviour: ``success``, ``fail``
        among the done episodes, ``success_rate`` rounded to 4 digits or None),
        ``range_image_dtype``, ``size_bytes`` (all files), ``created``, ``versions``,
        ``exploration`` (``{"strategy": "random"}`` or an active run's settings, with its
        ``rounds`` and how many have their model stored, ``rounds_fitted``).
    """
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
    summary = {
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
        # The sensor: its kind (no kind: the KURT3D's scanner) and its image.
        "sensor": attrs.get("scanner", {}).get("kind", "kurt3d"),
        "image_shape": list(attrs.get("feature_config", {}).get("image_shape", (360, 360))),
        "size_bytes": _size_bytes(ds.path),
        "created": attrs["created"],
        "versions": attrs["versions"],
        "exploration": _exploration(ds),
    }
    return json_ready(summary, where="summary")


def _exploration(ds: Dataset) -> dict[str, Any]:
    """How the dataset's episodes were chosen; for an active run also its rounds."""
    exploration = ds.exploration
    if exploration.get("strategy") == "active":
        fitted = ds.group["active/fitted"]
        exploration["rounds"] = int(fitted.shape[0])
        # Round 0 is random and has no model: the rounds after it that have theirs.
        exploration["rounds_fitted"] = int(ds.rounds()["fitted"].sum())
    return exploration
