"""The ``svm`` kind's members in a model file: the paper's model as arrays (schema 1 and 2).

:mod:`afford.io.models` holds the file (zip of ``.npy`` members, metadata JSON, checksum) and
dispatches on the metadata's ``kind``; this module is what is particular to the kind ``"svm"``
(:class:`afford.learning.AffordanceModel`): its members (the table in :mod:`afford.io.models`),
their size limits, and the model built from them, every index and number checked.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.learning.config import LearningConfig
from afford.learning.model import AffordanceModel, from_arrays
from afford.learning.pipeline import BehaviourModel
from afford.validation import from_dict

__all__ = ["MEMBERS", "linear_arrays", "most_elements", "build_linear"]

MEMBERS = {
    "metadata": np.uint8,
    "scaler_min": np.float64,
    "scaler_scale": np.float64,
    "selected": np.int64,
    "selected_offsets": np.int64,
    "coef": np.float64,
    "intercept": np.float64,
    "relevance": np.float64,
}


def linear_arrays(model: AffordanceModel) -> dict[str, np.ndarray]:
    """The array members of an ``svm`` model's file (all but ``metadata``)."""
    behaviours = model.behaviours_
    sizes = [b.selected.size for b in behaviours]
    return {
        "scaler_min": np.asarray(model.scaler_min_, np.float64),
        "scaler_scale": np.asarray(model.scaler_scale_, np.float64),
        "selected": np.concatenate([b.selected for b in behaviours]).astype(np.int64),
        "selected_offsets": np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        "coef": np.concatenate([b.coef for b in behaviours]).astype(np.float64),
        "intercept": np.array([b.intercept for b in behaviours], np.float64),
        "relevance": np.stack([b.relevance for b in behaviours]).astype(np.float64),
    }


def most_elements(k: int, n_features: int) -> dict[str, int]:
    """The most elements each member may hold for ``k`` behaviours on ``n_features``."""
    return {
        "scaler_min": n_features,
        "scaler_scale": n_features,
        "selected": k * n_features,
        "coef": k * n_features,
        "selected_offsets": k + 1,
        "intercept": k,
        "relevance": k * n_features,
    }


def behaviour_config(
    refuse: Callable[[str], InputError],
    path: Path,
    metadata: dict[str, Any],
    info: dict[str, Any],
    b: int,
) -> LearningConfig:
    """The config of behaviour ``b`` from its metadata (either version)."""
    where = f"{path}: behaviours[{b}]"
    try:
        if metadata["schema_version"] == 1:
            learning = metadata.get("learning") or {}
            settings = {key: learning[key] for key in learning if key != "n_features"}
            return from_dict(
                LearningConfig,
                {**settings, "n_relevant": info.get("n_features"), "C": info.get("C")},
                where=where,
            )
        return from_dict(LearningConfig, info.get("config"), where=f"{where}.config")
    except InputError as error:
        raise refuse(f"behaviour {b}: bad settings ({error})") from None


def build_linear(
    refuse: Callable[[str], InputError],
    path: Path,
    metadata: dict[str, Any],
    arrays: dict[str, np.ndarray],
    *,
    n_features: int,
    classes: list[np.ndarray],
    class_counts: np.ndarray,
    single_output: bool,
) -> AffordanceModel:
    """The ``svm`` model of a file's arrays, every index and number checked.

    Parameters
    ----------
    refuse : callable
        ``refuse(reason)`` is the :class:`InputError` naming the file.
    metadata : dict
        The file's metadata (``behaviours`` already checked to be a non-empty list of dicts).
    arrays : dict
        The members, dtypes checked.
    n_features, classes, class_counts, single_output
        What :mod:`afford.io.models` read and checked of the metadata.
    """
    infos = metadata["behaviours"]
    k = len(infos)
    shapes = {
        "scaler_min": (n_features,),
        "scaler_scale": (n_features,),
        "selected_offsets": (k + 1,),
        "intercept": (k,),
        "relevance": (k, n_features),
    }
    for name, shape in shapes.items():
        if arrays[name].shape != shape:
            raise refuse(f"member {name!r} has shape {arrays[name].shape}, expected {shape}")
    offsets, selected, coef = arrays["selected_offsets"], arrays["selected"], arrays["coef"]
    if selected.ndim != 1 or coef.shape != selected.shape:
        raise refuse("selected and coef must be 1-D arrays of one length")
    if offsets[0] != 0 or offsets[-1] != selected.size or np.any(np.diff(offsets) < 0):
        raise refuse("selected_offsets are inconsistent")
    for name in ("scaler_min", "scaler_scale", "coef", "intercept", "relevance"):
        if not np.isfinite(arrays[name]).all():
            raise refuse(f"member {name!r} holds NaN or infinity")

    behaviours, configs = [], []
    scaler_min, scaler_scale = arrays["scaler_min"].copy(), arrays["scaler_scale"].copy()
    for b in range(k):
        idx = selected[offsets[b] : offsets[b + 1]].copy()
        if idx.size and (idx[0] < 0 or idx[-1] >= n_features or np.any(np.diff(idx) <= 0)):
            raise refuse(f"behaviour {b}: selected indices out of range or not ascending")
        info = infos[b]
        if info.get("n_selected") != idx.size:
            raise refuse(f"behaviour {b}: metadata disagrees with the arrays")
        configs.append(behaviour_config(refuse, path, metadata, info, b))
        behaviours.append(
            BehaviourModel(
                selected=idx,
                scale=scaler_scale[idx],
                offset=scaler_min[idx],
                coef=coef[offsets[b] : offsets[b + 1]].copy(),
                intercept=float(arrays["intercept"][b]),
                relevance=arrays["relevance"][b].copy(),
            )
        )
    try:
        learning = metadata.get("learning") or {}
        config = None
        if metadata["schema_version"] >= 2:
            config = from_dict(LearningConfig, learning, where="learning")
    except InputError as error:
        raise refuse(f"bad learning settings ({error})") from None
    return from_arrays(
        behaviours,
        classes=classes,
        single_output=single_output,
        configs=configs,
        class_counts=class_counts,
        scaler_min=scaler_min,
        scaler_scale=scaler_scale,
        config=config,
        feature_config=metadata.get("feature_config"),
        scanner=metadata.get("scanner"),
    )
