"""The ``hgb`` kind's members in a model file: boosted trees as plain arrays (no pickle).

:mod:`afford.io.models` holds the file (zip of ``.npy`` members, metadata JSON, checksum) and
dispatches on the metadata's ``kind``; this module is what differs for the kind ``"hgb"``
(:class:`afford.learning.BoostedAffordanceModel`, schema version 3). For ``k`` behaviours with
``T`` trees and ``M`` nodes in all:

=====================  ==============  =========================================================
member                 dtype, shape    content
=====================  ==============  =========================================================
``behaviour_trees``    int64 (k + 1,)  behaviour ``b`` has trees ``bt[b]:bt[b + 1]``
``tree_nodes``         int64 (T + 1,)  tree ``t`` has nodes ``tn[t]:tn[t + 1]``, its root first
``node_feature``       int64 (M,)      split feature (0 at a leaf)
``node_threshold``     float64 (M,)    a row goes left where ``x[feature] <= threshold``
``node_left``          int64 (M,)      children, indexed within the tree, after their parent
``node_right``         int64 (M,)
``node_leaf``          uint8 (M,)      1 at a leaf
``node_value``         float64 (M,)    a leaf's log-odds contribution
``baseline``           float64 (k,)    log-odds before any tree
=====================  ==============  =========================================================

These are the fields of scikit-learn's tree predictors that prediction reads (its bins are not
needed: the thresholds are raw feature values). Loading checks that every walk ends: a child is
always after its parent within its tree, so a walk reaches a leaf within the tree's size.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.learning.boosting import BoostedAffordanceModel, BoostedBehaviour, boosted_from_arrays
from afford.learning.config import BoostingConfig
from afford.validation import from_dict

__all__ = ["MEMBERS", "boosted_arrays", "boosted_behaviour_info", "most_elements", "build_boosted"]

MEMBERS = {
    "metadata": np.uint8,
    "behaviour_trees": np.int64,
    "tree_nodes": np.int64,
    "node_feature": np.int64,
    "node_threshold": np.float64,
    "node_left": np.int64,
    "node_right": np.int64,
    "node_leaf": np.uint8,
    "node_value": np.float64,
    "baseline": np.float64,
}


def boosted_arrays(model: BoostedAffordanceModel) -> dict[str, np.ndarray]:
    """The array members of a boosted model's file (all but ``metadata``)."""
    behaviours = model.behaviours_
    trees = [b.n_trees for b in behaviours]
    node_offsets = [np.zeros(1, np.int64)]
    total = 0
    for b in behaviours:
        node_offsets.append(b.tree_offsets[1:] + total)
        total += int(b.tree_offsets[-1])

    def joined(name: str, dtype: Any) -> np.ndarray:
        return np.concatenate([getattr(b, name) for b in behaviours]).astype(dtype)

    return {
        "behaviour_trees": np.concatenate([[0], np.cumsum(trees)]).astype(np.int64),
        "tree_nodes": np.concatenate(node_offsets).astype(np.int64),
        "node_feature": joined("feature", np.int64),
        "node_threshold": joined("threshold", np.float64),
        "node_left": joined("left", np.int64),
        "node_right": joined("right", np.int64),
        "node_leaf": joined("leaf", np.uint8),
        "node_value": joined("value", np.float64),
        "baseline": np.array([b.baseline for b in behaviours], np.float64),
    }


def boosted_behaviour_info(behaviour: BoostedBehaviour) -> dict[str, int]:
    """What the metadata says of one behaviour's trees (checked against the arrays)."""
    return {
        "n_trees": behaviour.n_trees,
        "n_nodes": int(behaviour.tree_offsets[-1]),
        "n_selected": int(behaviour.selected.size),
    }


def most_elements(metadata: dict[str, Any]) -> dict[str, int]:
    """The most elements each member may hold by the metadata's tree and node counts (empty
    when those are malformed: refused by name after the checksum)."""
    behaviours = metadata.get("behaviours")
    if not isinstance(behaviours, list):
        return {}
    counts = [(b.get("n_trees"), b.get("n_nodes")) for b in behaviours if isinstance(b, dict)]
    if len(counts) != len(behaviours) or not all(
        isinstance(n, int) and not isinstance(n, bool) and n >= 0 for pair in counts for n in pair
    ):
        return {}
    trees, nodes = sum(t for t, _ in counts), sum(n for _, n in counts)
    k = len(behaviours)
    limits = {"behaviour_trees": k + 1, "tree_nodes": trees + 1, "baseline": k}
    return limits | {name: nodes for name in MEMBERS if name.startswith("node_")}


def build_boosted(
    refuse: Callable[[str], InputError],
    path: Path,
    metadata: dict[str, Any],
    arrays: dict[str, np.ndarray],
    *,
    n_features: int,
    classes: list[np.ndarray],
    class_counts: np.ndarray,
    single_output: bool,
) -> BoostedAffordanceModel:
    """The boosted model of a file's arrays, every structure and value checked.

    Parameters
    ----------
    refuse : callable
        ``refuse(reason)`` is the :class:`InputError` naming the file.
    path : Path
        The file (named in settings' errors).
    metadata : dict
        The file's metadata (``behaviours`` already checked to be a non-empty list).
    arrays : dict
        The members, dtypes checked.
    n_features, classes, class_counts, single_output
        What :mod:`afford.io.models` read and checked of the metadata.
    """
    infos = metadata["behaviours"]
    k = len(infos)
    per_tree, per_node = arrays["behaviour_trees"], arrays["tree_nodes"]
    if per_tree.shape != (k + 1,) or arrays["baseline"].shape != (k,):
        raise refuse(f"behaviour_trees and baseline must describe {k} behaviours")
    if per_node.ndim != 1 or per_node.size < 1:
        raise refuse(f"member 'tree_nodes' has shape {per_node.shape}: not (trees + 1,)")
    if per_tree[0] != 0 or np.any(np.diff(per_tree) < 0) or per_tree[-1] != per_node.size - 1:
        raise refuse("behaviour_trees are inconsistent with tree_nodes")
    if per_node[0] != 0 or np.any(np.diff(per_node) < 1):
        raise refuse("tree_nodes are inconsistent (every tree holds one node at least)")
    m = int(per_node[-1])
    node_names = [name for name in MEMBERS if name.startswith("node_")]
    for name in node_names:
        if arrays[name].shape != (m,):
            raise refuse(f"member {name!r} has shape {arrays[name].shape}, expected {(m,)}")
    leaf = arrays["node_leaf"]
    if np.any(leaf > 1):
        raise refuse("member 'node_leaf' holds values other than 0 and 1")
    leaf = leaf.astype(bool)
    sizes = np.diff(per_node)
    local = np.arange(m) - np.repeat(per_node[:-1], sizes)
    size = np.repeat(sizes, sizes)
    left, right, feature = arrays["node_left"], arrays["node_right"], arrays["node_feature"]
    inner = ~leaf
    if np.any(inner & ~((left > local) & (left < size) & (right > local) & (right < size))):
        raise refuse("a split's children are not after it in its tree")
    if np.any((feature < 0) | (feature >= n_features)):
        raise refuse(f"node features out of range for {n_features} features")
    if np.isnan(arrays["node_threshold"][inner]).any():
        raise refuse("member 'node_threshold' holds NaN")
    for name in ("node_value", "baseline"):
        if not np.isfinite(arrays[name]).all():
            raise refuse(f"member {name!r} holds NaN or infinity")

    behaviours, configs = [], []
    for b, info in enumerate(infos):
        first, last = int(per_tree[b]), int(per_tree[b + 1])
        start, stop = int(per_node[first]), int(per_node[last])
        behaviour = BoostedBehaviour(
            tree_offsets=per_node[first : last + 1] - start,
            feature=feature[start:stop].copy(),
            threshold=arrays["node_threshold"][start:stop].copy(),
            left=left[start:stop].copy(),
            right=right[start:stop].copy(),
            leaf=leaf[start:stop].copy(),
            value=arrays["node_value"][start:stop].copy(),
            baseline=float(arrays["baseline"][b]),
        )
        if not isinstance(info, dict) or any(
            info.get(key) != value for key, value in boosted_behaviour_info(behaviour).items()
        ):
            raise refuse(f"behaviour {b}: metadata disagrees with the arrays")
        try:
            where = f"{path}: behaviours[{b}].config"
            configs.append(from_dict(BoostingConfig, info.get("config"), where=where))
        except InputError as error:
            raise refuse(f"behaviour {b}: bad settings ({error})") from None
        behaviours.append(behaviour)
    try:
        config = from_dict(BoostingConfig, metadata.get("learning"), where="learning")
    except InputError as error:
        raise refuse(f"bad learning settings ({error})") from None
    return boosted_from_arrays(
        behaviours,
        classes=classes,
        single_output=single_output,
        configs=configs,
        class_counts=class_counts,
        n_features=n_features,
        config=config,
        feature_config=metadata.get("feature_config"),
        scanner=metadata.get("scanner"),
    )
