"""The Appendix's perceptual representations, and their features from a cached dataset.

The paper's Appendix compares grids of 1 x 1, 2 x 2, 5 x 5, 10 x 10 and 20 x 20 cells and the
5 x 5 grid with its four overlapping (half-cell-shifted) layers (:data:`CONFIGS`), each cell
described by the same 39 features (:mod:`afford.perception.layout`). A dataset stores the
features of one representation (the paper's 5 x 5 with overlap) and every range image, so the
others are recomputed from the images (:func:`config_features`), once per dataset and
representation, and cached beside the datasets.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.context import ExperimentContext, cache_key
from afford.perception.layout import FeatureConfig

__all__ = [
    "CONFIGS",
    "ENVIRONMENTS",
    "OVERLAP",
    "compute_features",
    "config_features",
    "feature_config",
    "feature_paths",
    "load_features",
    "representations",
]

#: The environments of the parameter study: name -> (sampler, what the paper calls it). Here
#: rather than in :mod:`afford.experiments.parameters` so that its plots can read it too.
ENVIRONMENTS: dict[str, tuple[str, str]] = {
    "boxes": ("hanging", "only boxes (the body-size data, hanging boxes)"),
    "simple": ("clutter", "all simple objects (the 5.1 clutter data)"),
}

#: The Appendix's representations: name -> :class:`FeatureConfig` fields (the rest default).
CONFIGS: dict[str, dict[str, Any]] = {
    "1x1": {"grid_size": 1, "overlap": False},
    "2x2": {"grid_size": 2, "overlap": False},
    "5x5": {"grid_size": 5, "overlap": False},
    "10x10": {"grid_size": 10, "overlap": False},
    "20x20": {"grid_size": 20, "overlap": False},
    "5x5 overlap": {"grid_size": 5, "overlap": True},
}
#: The representation with the four overlapping layers (the paper's choice, 3900 features).
OVERLAP = "5x5 overlap"


def feature_config(name: str) -> FeatureConfig:
    """The :class:`FeatureConfig` of the representation ``name`` of :data:`CONFIGS`."""
    return FeatureConfig(**CONFIGS[name])


def representations() -> list[dict[str, Any]]:
    """Per representation of :data:`CONFIGS`: ``config``, ``grid_size``, ``overlap``,
    ``layers``, ``cells`` (over all layers) and ``features`` (the layout's vector length)."""
    out = []
    for name in CONFIGS:
        c = feature_config(name)
        out.append(
            {
                "config": name,
                "grid_size": c.grid_size,
                "overlap": c.overlap,
                "layers": c.n_layers,
                "cells": c.n_cells,
                "features": c.vector_length,
            }
        )
    return out


# -- features ---------------------------------------------------------------------------------


def compute_features(
    images: Any, done: np.ndarray, configs: Sequence[FeatureConfig], scanner: Any, *, block=64
) -> list[np.ndarray]:
    """The features of every done episode for each of ``configs``, from the range images.

    Parameters
    ----------
    images : (N, rows, cols) float32 array-like (a dataset's ``range_images``)
        Read ``block`` episodes at a time, so the images are read once for all configs.
    done : (N,) bool
    configs : sequence of FeatureConfig
    scanner : ScannerSpec
        The dataset's scanner.

    Returns
    -------
    list of (n_done, vector_length) float32 arrays, one per config.
    """
    from concurrent.futures import ThreadPoolExecutor

    from afford.perception import FeatureExtractor

    extractors = [FeatureExtractor(c, scanner) for c in configs]
    rows = np.flatnonzero(done)
    out = [np.empty((rows.size, c.vector_length), np.float32) for c in configs]
    # The numba kernels release the GIL: two threads use both cores.
    with ThreadPoolExecutor(2) as pool:
        for start in range(0, rows.size, block):
            picked = rows[start : start + block]
            stack = np.asarray(images[int(picked[0]) : int(picked[-1]) + 1])
            stack = stack[picked - picked[0]]
            for extractor, array in zip(extractors, out, strict=True):
                array[start : start + picked.size] = np.stack(list(pool.map(extractor, stack)))
    return out


def feature_paths(ctx: ExperimentContext, dataset: Path, names: Sequence[str]) -> dict:
    """Per representation of ``names``, where its features of ``dataset``'s done episodes lie:
    None for the dataset's own representation (read as stored), else the cache file
    ``data_dir/features/<dataset>-<config>-<key>.npy``, recomputed from the range images
    where missing (all missing representations in one pass over the images)."""
    from afford import versions
    from afford._files import atomic_save_npy
    from afford.config import to_dict
    from afford.io.datasets import open_dataset

    data = open_dataset(dataset)
    configs = data.configs()
    folder = ctx.data_dir / "features"
    paths: dict[str, Path | None] = {}
    for name in names:
        config = feature_config(name)
        if config == configs["features"]:
            paths[name] = None
            continue
        key = cache_key(
            {"dataset": dataset.name, "features": to_dict(config), "afford": versions()["afford"]}
        )
        paths[name] = folder / f"{dataset.stem}-{name.replace(' ', '-')}-{key}.npy"
    missing = {name: path for name, path in paths.items() if path and not path.exists()}
    if missing:
        ctx.say(0, 1, f"features of {', '.join(missing)} for {dataset.name}")
        done = np.asarray(data.done, bool)
        arrays = compute_features(
            data.range_images, done, [feature_config(n) for n in missing], configs["scanner"]
        )
        folder.mkdir(parents=True, exist_ok=True)
        for path, array in zip(missing.values(), arrays, strict=True):
            atomic_save_npy(path, array)
    return paths


def load_features(dataset: Path, path: Path | None) -> np.ndarray:
    """The (n_done, F) float32 features at ``path`` of :func:`feature_paths` (None: those
    ``dataset`` stores, of its done episodes)."""
    if path is not None:
        return np.load(path, allow_pickle=False)
    from afford.io.datasets import open_dataset

    data = open_dataset(dataset)
    return np.asarray(data.features[:], np.float32)[np.asarray(data.done, bool)]


def config_features(ctx: ExperimentContext, dataset: Path, names: Sequence[str]) -> dict:
    """Per representation of ``names``, the (n_done, F) float32 features of ``dataset``'s done
    episodes (:func:`feature_paths`, then :func:`load_features`)."""
    return {
        name: load_features(dataset, path)
        for name, path in feature_paths(ctx, dataset, names).items()
    }
