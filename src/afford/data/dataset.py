"""Reading an exploration dataset: arrays, scenes and metadata for the learning code and users."""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.data import store
from afford.errors import InputError


class SceneList(Sequence):
    """The scenes of a dataset, read and parsed on access (``Scene`` objects)."""

    def __init__(self, dataset: Dataset) -> None:
        self._dataset = dataset

    def __len__(self) -> int:
        return self._dataset.n_episodes

    def __getitem__(self, index: Any) -> Any:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(len(self)))]
        k = int(index)
        if not -len(self) <= k < len(self):
            raise IndexError(f"episode {k} out of range 0..{len(self) - 1}")
        return self._dataset.scene(k) if self._dataset.done[k] else None

    def __iter__(self) -> Iterator[Any]:
        for k in range(len(self)):
            yield self[k]


class Dataset:
    """An exploration dataset opened for reading (:func:`open_dataset`).

    Arrays are read from disk on first access and kept; ``range_images`` stays on disk (a
    ``zarr.Array``: index it to read, e.g. ``ds.range_images[:10]``). Episodes not yet done
    read as fill values: NaN features, effects and images, outcome -1, seed 0, empty scene.

    Attributes
    ----------
    path : Path
    attrs : dict
        The dataset's attributes: ``dataset_id``, ``sampler``, ``params``, ``seed``,
        ``n_episodes``, ``robot``, ``scanner``, ``sim``, ``feature_config``, ``behaviour_names``,
        ``effect_names``, ``versions``, ``created``, ...
    group : zarr.Group
        The underlying store.
    """

    def __init__(self, path: Path, group: Any) -> None:
        self.path = path
        self.group = group
        self.attrs: dict[str, Any] = dict(group.attrs)
        self._loaded: dict[str, np.ndarray] = {}

    def __repr__(self) -> str:
        return (
            f"Dataset({str(self.path)!r}, sampler={self.attrs['sampler']!r}, "
            f"episodes={self.n_episodes}, done={int(self.done.sum())})"
        )

    @property
    def n_episodes(self) -> int:
        """Number of episodes ``N`` the dataset holds room for."""
        return int(self.attrs["n_episodes"])

    @property
    def behaviour_names(self) -> list[str]:
        """Names of the seven behaviours (the ``behaviour`` axis)."""
        return list(self.attrs["behaviour_names"])

    @property
    def effect_names(self) -> list[str]:
        """Names along the ``effect`` axis of :attr:`effects`."""
        return list(self.attrs["effect_names"])

    def _array(self, name: str) -> np.ndarray:
        if name not in self._loaded:
            self._loaded[name] = store.read_array(self.group, name, str(self.path))
        return self._loaded[name]

    @property
    def features(self) -> np.ndarray:
        """Feature vectors ``f_k``; shape (N, n_features), float32."""
        return self._array("features")

    @property
    def outcomes(self) -> np.ndarray:
        """Results ``r_k^i``; shape (N, n_behaviours), int8: 1 success, 0 fail, -1 not done."""
        return self._array("outcomes")

    @property
    def effects(self) -> np.ndarray:
        """What each behaviour achieved; shape (N, n_behaviours, n_effects), float32."""
        return self._array("effects")

    @property
    def done(self) -> np.ndarray:
        """Which episodes are stored; shape (N,), bool."""
        return self._array("done")

    @property
    def episode_seed(self) -> np.ndarray:
        """Each episode's seed; shape (N,), uint64 (0 where not done)."""
        return self._array("episode_seed")

    @property
    def range_images(self) -> Any:
        """Range images in metres, on disk; a ``zarr.Array`` of shape (N, rows, cols), float32."""
        return self.group["range_images"]

    @property
    def scenes(self) -> SceneList:
        """The scene of each episode, parsed on access (``None`` for an episode not done)."""
        return SceneList(self)

    def scene_json(self, k: int) -> str:
        """The scene of episode ``k`` as stored (``Scene.to_json()`` text)."""
        self._check_done(k)
        return str(self.group["scenes"][k])

    def scene(self, k: int) -> Any:
        """The scene of episode ``k`` as an ``afford.sim.scene.Scene``."""
        from afford.sim.scene import Scene

        return Scene.from_json(self.scene_json(k))

    def _check_done(self, k: int) -> None:
        if not -self.n_episodes <= k < self.n_episodes:
            raise IndexError(f"episode {k} out of range 0..{self.n_episodes - 1}")
        if not self.done[k]:
            raise InputError("episode", k, "is not done yet in this dataset (resume the run)")

    def configs(self) -> dict[str, Any]:
        """The ``RobotSpec``, ``ScannerSpec``, ``SimConfig`` and ``FeatureConfig`` it used."""
        from afford.data.episode import run_configs

        robot, scanner, sim, features = run_configs(store.run_config_from_attrs(self.attrs))
        return {"robot": robot, "scanner": scanner, "sim": sim, "features": features}

    def to_xarray(self) -> Any:
        """The dataset as a lazy ``xarray.Dataset`` (needs ``pip install 'afford[xarray]'``)."""
        try:
            import xarray
        except ImportError:
            raise InputError(
                "to_xarray", str(self.path), "needs xarray: pip install 'afford[xarray]'"
            ) from None
        return xarray.open_zarr(str(self.path), consolidated=False, zarr_format=3)


def open_dataset(path: str | os.PathLike) -> Dataset:
    """Open an exploration dataset written by :func:`afford.data.explore`.

    Parameters
    ----------
    path : path
        The dataset directory.

    Returns
    -------
    Dataset

    Raises
    ------
    InputError
        If ``path`` is missing, not an afford dataset, or corrupt.
    """
    path = Path(path)
    return Dataset(path, store.check_store(path, mode="r"))
