"""Comparing two exploration datasets array by array (shared by the data tests)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import zarr

from afford.data import open_dataset

ARRAYS = ("range_images", "features", "outcomes", "effects", "episode_seed", "scenes", "done")


def arrays(path: Path) -> dict[str, np.ndarray]:
    """Every stored array of a dataset, read with plain zarr."""
    group = zarr.open_group(str(path), mode="r")
    return {name: np.asarray(group[name][:]) for name in ARRAYS}


def assert_same_arrays(a: Path, b: Path) -> None:
    """The two datasets hold identical arrays."""
    left, right = arrays(a), arrays(b)
    for name in ARRAYS:
        np.testing.assert_array_equal(left[name], right[name], err_msg=name)


def attrs(path: Path) -> dict:
    """A dataset's attributes without its creation time."""
    found = dict(open_dataset(path).attrs)
    found.pop("created")
    return found
