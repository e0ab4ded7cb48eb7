"""Exploration datasets on disk: the format (a zarr v3 group in one directory) and its reader.

This module owns the format: the marker and schema version, the arrays with their dimension
names, dtypes and fill values, and the checks that tell an afford dataset from anything else.
:func:`open_dataset` is its one loader. The writer, the exploration's resumable machinery
(blocks, done marks, locks), is :mod:`afford.data.store`, which creates datasets in this format.
``docs/dataset.md`` describes the layout.

A dataset of an older or newer schema version is refused with one line naming both versions.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.io.integrity import (
    CHECKSUM_CODEC,
    CheckedArray,
    CorruptChunks,
    describe_episodes,
    is_checksummed,
    read_checked,
    verify_arrays,
)

__all__ = [
    "ACTIVE_EPISODE_ARRAYS",
    "ACTIVE_GROUP",
    "ACTIVE_ROUND_ARRAYS",
    "COORD_ARRAYS",
    "EPISODE_ARRAYS",
    "FORMAT",
    "RANGE_IMAGE_DTYPE",
    "SCHEMA_VERSION",
    "CHECKSUM_CODEC",
    "CheckedArray",
    "CorruptChunks",
    "Dataset",
    "SceneList",
    "config_objects",
    "describe_episodes",
    "is_afford_dataset",
    "open_dataset",
    "open_group",
    "read_array",
    "read_checked",
]

#: Marks a zarr group as an afford exploration dataset (attribute ``afford_format``).
FORMAT = "afford.exploration"
#: Version of this layout; bumped on any incompatible change. afford 0.2.0 wrote version 1.
SCHEMA_VERSION = 1
#: Storage dtype of the range images. float32, as computed: float16 would round returns at
#: 4-8 m by up to 2 mm, and features recomputed from such images differ from the stored ones
#: (docs/dataset.md has the measurements); float32 costs ~2.6 x the bytes (~180 kB/episode).
RANGE_IMAGE_DTYPE = np.dtype("float32")

#: Arrays of one episode each, their dimension names (xarray reads these) and fill values.
EPISODE_ARRAYS: dict[str, tuple[tuple[str, ...], Any]] = {
    "range_images": (("episode", "row", "col"), float("nan")),
    "features": (("episode", "feature"), float("nan")),
    "outcomes": (("episode", "behaviour"), -1),
    "effects": (("episode", "behaviour", "effect"), float("nan")),
    "episode_seed": (("episode",), 0),
    "scenes": (("episode",), ""),
    "done": (("episode",), False),
}
#: Coordinate arrays: the names along the behaviour and effect axes.
COORD_ARRAYS = ("behaviour", "effect")
#: The group of active exploration's arrays (a dataset whose ``exploration`` attribute has
#: ``strategy`` "active"; docs/dataset.md, "Active exploration"). Random datasets have none.
ACTIVE_GROUP = "active"
#: Its per-episode arrays (chunked like the episodes): dimension names, fill value, dtype.
ACTIVE_EPISODE_ARRAYS: dict[str, tuple[tuple[str, ...], Any, Any]] = {
    "candidate": (("episode",), -1, np.dtype("int32")),
    "uncertainty": (("episode",), float("nan"), np.dtype("float64")),
}
#: Its per-round arrays, the model each round scored its pool with (one round a chunk).
ACTIVE_ROUND_ARRAYS: dict[str, tuple[tuple[str, ...], Any, Any]] = {
    "fitted": (("round",), False, np.dtype("bool")),
    "trained_on": (("round",), 0, np.dtype("int64")),
    "reselected": (("round", "behaviour"), False, np.dtype("bool")),
    "selected": (("round", "behaviour", "slot"), -1, np.dtype("int32")),
    "scale": (("round", "behaviour", "slot"), float("nan"), np.dtype("float64")),
    "offset": (("round", "behaviour", "slot"), float("nan"), np.dtype("float64")),
    "coef": (("round", "behaviour", "slot"), float("nan"), np.dtype("float64")),
    "intercept": (("round", "behaviour"), float("nan"), np.dtype("float64")),
    "margin_scale": (("round", "behaviour"), float("nan"), np.dtype("float64")),
}
#: The dtypes a reader relies on (the range images' is :data:`RANGE_IMAGE_DTYPE`).
ARRAY_DTYPES = {
    "outcomes": np.dtype("int8"),
    "done": np.dtype("bool"),
    "episode_seed": np.dtype("uint64"),
    "features": np.dtype("float32"),
    "effects": np.dtype("float32"),
}

_WHERE = "dataset"


def _root_metadata(path: Path) -> dict[str, Any]:
    """The parsed ``zarr.json`` of ``path``, or an :class:`InputError` saying what it is."""
    if not path.exists():
        raise InputError(_WHERE, str(path), "does not exist")
    if not path.is_dir():
        raise InputError(_WHERE, str(path), "is a file, not an afford dataset directory")
    meta_path = path / "zarr.json"
    if not meta_path.is_file():
        hint = "is empty" if not any(path.iterdir()) else "has no zarr.json"
        raise InputError(_WHERE, str(path), f"is not an afford dataset: the directory {hint}")
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise InputError(
            _WHERE, str(path), f"is corrupt: zarr.json is not valid JSON ({error})"
        ) from None
    except RecursionError:
        raise InputError(_WHERE, str(path), "is corrupt: zarr.json is nested too deeply") from None
    if not isinstance(meta, dict):
        raise InputError(_WHERE, str(path), "is corrupt: zarr.json is not a JSON object")
    return meta


def is_afford_dataset(path: str | os.PathLike) -> bool:
    """Whether ``path`` carries the afford dataset marker (even if its arrays are damaged)."""
    try:
        meta = _root_metadata(Path(path))
    except InputError:
        return False
    attrs = meta.get("attributes")
    return isinstance(attrs, dict) and attrs.get("afford_format") == FORMAT


def _check_schema(path: Path, attrs: Any) -> None:
    if not isinstance(attrs, dict) or attrs.get("afford_format") != FORMAT:
        raise InputError(
            _WHERE,
            str(path),
            f"is a zarr group but not an afford dataset (no afford_format = {FORMAT!r} attribute)",
        )
    version = attrs.get("schema_version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise InputError(_WHERE, str(path), f"is corrupt: schema_version is {version!r}")
    if version > SCHEMA_VERSION:
        raise InputError(
            _WHERE,
            str(path),
            f"has schema version {version}; this afford reads "
            f"up to {SCHEMA_VERSION}: upgrade afford",
        )
    if version < SCHEMA_VERSION:
        raise InputError(
            _WHERE,
            str(path),
            f"has the old schema version {version}; this afford "
            f"reads {SCHEMA_VERSION}: re-run the exploration",
        )


def _check_arrays(path: Path, group: Any, attrs: dict[str, Any]) -> None:
    import zarr

    n = attrs.get("n_episodes")
    if not isinstance(n, int) or n < 1:
        raise InputError(_WHERE, str(path), f"is corrupt: n_episodes is {n!r}")
    block = attrs.get("block_size")
    for name in (*EPISODE_ARRAYS, *COORD_ARRAYS):
        try:
            array = group[name]
        except Exception as error:  # noqa: BLE001 - KeyError or a damaged zarr.json
            reason = "missing" if isinstance(error, KeyError) else f"unreadable ({error})"
            raise InputError(_WHERE, str(path), f"is corrupt: array {name!r} is {reason}") from None
        if not isinstance(array, zarr.Array):
            raise InputError(_WHERE, str(path), f"is corrupt: {name!r} is not an array")
        if name in EPISODE_ARRAYS and (array.shape[:1] != (n,) or array.chunks[:1] != (block,)):
            raise InputError(
                _WHERE,
                str(path),
                f"is corrupt: array {name!r} has shape "
                f"{array.shape} and chunks {array.chunks}, expected {n} "
                f"episodes in chunks of {block}",
            )
    for name, dtype in ARRAY_DTYPES.items():
        if group[name].dtype != dtype:
            raise InputError(
                _WHERE,
                str(path),
                f"is corrupt: array {name!r} has dtype {group[name].dtype}, expected {dtype}",
            )
    if _is_active(attrs):
        _check_active(path, group, n)


def _is_active(attrs: dict[str, Any]) -> bool:
    exploration = attrs.get("exploration")
    return isinstance(exploration, dict) and exploration.get("strategy") == "active"


def _check_active(path: Path, group: Any, n: int) -> None:
    """An active dataset's own arrays are there, with their dtypes and the episodes' length."""
    for name, (_, _, dtype) in {**ACTIVE_EPISODE_ARRAYS, **ACTIVE_ROUND_ARRAYS}.items():
        key = f"{ACTIVE_GROUP}/{name}"
        try:
            array = group[key]
        except Exception:  # noqa: BLE001 - KeyError or a damaged zarr.json
            raise InputError(_WHERE, str(path), f"is corrupt: array {key!r} is missing") from None
        if array.dtype != dtype or (name in ACTIVE_EPISODE_ARRAYS and array.shape != (n,)):
            raise InputError(
                _WHERE,
                str(path),
                f"is corrupt: array {key!r} has shape {array.shape} and dtype {array.dtype}",
            )


def open_group(path: str | os.PathLike, *, mode: str = "r", store: Any = None) -> Any:
    """Open and validate a dataset, returning its ``zarr.Group``.

    Parameters
    ----------
    path : path
        The dataset directory.
    mode : {"r", "r+"}
        zarr's open mode.
    store : zarr store, optional
        The store to open the group on (default: zarr's own for ``path``); the writer passes
        its durable local store.

    Raises
    ------
    InputError
        If ``path`` is missing, a file, a foreign directory or zarr group, of another schema
        version, or corrupt (an array missing or of the wrong shape, chunks or dtype).
    """
    import zarr

    path = Path(path)
    meta = _root_metadata(path)
    if meta.get("zarr_format") != 3 or meta.get("node_type") != "group":
        raise InputError(
            _WHERE, str(path), "is not an afford dataset: zarr.json is not a zarr v3 group"
        )
    attrs = meta.get("attributes")
    _check_schema(path, attrs)
    try:
        group = zarr.open_group(str(path) if store is None else store, mode=mode, zarr_format=3)
    except Exception as error:  # noqa: BLE001 - any zarr failure here means a damaged store
        raise InputError(
            _WHERE, str(path), f"is corrupt: {type(error).__name__}: {error}"
        ) from None
    _check_arrays(path, group, attrs)
    return group


def read_array(group: Any, name: str, where: str) -> np.ndarray:
    """The whole array ``name`` of the dataset group.

    A damaged chunk is a :class:`CorruptChunks` (an :class:`InputError`) naming the dataset
    ``where``, the array and the episodes of the damaged chunks.
    """
    per_episode = name not in COORD_ARRAYS
    return np.asarray(read_checked(group[name], slice(None), name, where, per_episode=per_episode))


def config_objects(
    robot: dict[str, Any], scanner: dict[str, Any], sim: dict[str, Any], features: dict[str, Any]
) -> tuple[Any, Any, Any, Any]:
    """The config objects of a dataset's ``robot``, ``scanner``, ``sim``, ``feature_config``.

    Returns
    -------
    tuple
        ``(RobotSpec, sensor, SimConfig, FeatureConfig)``: the sensor a ``ScannerSpec``,
        ``LidarSpec`` or ``DepthCameraSpec`` (:mod:`afford.sensors`).
    """
    from afford.config import from_dict
    from afford.perception.layout import FeatureConfig
    from afford.sensors.spec import sensor_from_dict
    from afford.sim.robot import RobotSpec
    from afford.sim.settings import SimConfig

    return (
        from_dict(RobotSpec, robot, where="robot"),
        sensor_from_dict(scanner, where="scanner"),
        from_dict(SimConfig, sim, where="sim"),
        from_dict(FeatureConfig, features, where="feature_config"),
    )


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
        """Names of the behaviours (the ``behaviour`` axis)."""
        return list(self.attrs["behaviour_names"])

    @property
    def effect_names(self) -> list[str]:
        """Names along the ``effect`` axis of :attr:`effects`."""
        return list(self.attrs["effect_names"])

    def _array(self, name: str) -> np.ndarray:
        if name not in self._loaded:
            self._loaded[name] = read_array(self.group, name, str(self.path))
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
    def range_images(self) -> CheckedArray:
        """Range images in metres, on disk, shape (N, rows, cols), float32: index it to read.

        A :class:`CheckedArray` (its ``array`` is the ``zarr.Array``): a damaged chunk raises
        :class:`CorruptChunks` naming its episodes.
        """
        return CheckedArray(self.group["range_images"], "range_images", str(self.path))

    @property
    def checksummed(self) -> bool:
        """Whether every array checksums its chunks (False for datasets of afford 0.2.0)."""
        return all(is_checksummed(self.group[name]) for name in (*EPISODE_ARRAYS, *COORD_ARRAYS))

    def verify(self) -> dict[str, Any]:
        """Read every chunk of every array, one at a time, and report the damaged ones.

        A chunk is damaged if it fails its CRC32C checksum or cannot be decoded. Without
        checksums (:attr:`checksummed` False: a dataset of afford 0.2.0) only chunks that no
        longer decode are found; a flipped bit inside compressed values may pass unseen.

        Returns
        -------
        dict
            ``checksummed`` (bool), ``chunks_read`` (int), ``corrupt`` (array name -> sorted
            episodes of its damaged chunks; ``None`` for the ``behaviour``/``effect`` names),
            ``episodes`` (sorted episodes affected in any array). Plain JSON data.
        """
        episode_arrays, name_arrays = list(EPISODE_ARRAYS), list(COORD_ARRAYS)
        if _is_active(self.attrs):
            episode_arrays += [f"{ACTIVE_GROUP}/{name}" for name in ACTIVE_EPISODE_ARRAYS]
            name_arrays += [f"{ACTIVE_GROUP}/{name}" for name in ACTIVE_ROUND_ARRAYS]
        return verify_arrays(self.group, episode_arrays, name_arrays)

    @property
    def exploration(self) -> dict[str, Any]:
        """How the episodes were chosen: ``{"strategy": "random"}`` (Algorithm 1, the paper's
        and every dataset without the attribute), or an active run's settings
        (``strategy``, ``round``, ``pool``, ``reselect_every``, ``block_size``, ``scorer``)."""
        return dict(self.attrs.get("exploration") or {"strategy": "random"})

    def rounds(self) -> dict[str, np.ndarray] | None:
        """An active dataset's own arrays, read whole (None for a random one).

        Returns
        -------
        dict or None
            ``candidate`` (N,) int32 and ``uncertainty`` (N,) float64 per episode, and per
            round (``R`` rounds, ``S`` slots) ``fitted`` (R,), ``trained_on`` (R,),
            ``reselected`` (R, k), ``selected`` (R, k, S) int32 (-1 past a behaviour's
            features), ``scale``, ``offset``, ``coef`` (R, k, S) and ``intercept``,
            ``margin_scale`` (R, k) float64; docs/dataset.md, "Active exploration".
        """
        if not _is_active(self.attrs):
            return None
        where = str(self.path)
        return {
            name: np.asarray(
                read_checked(
                    self.group[f"{ACTIVE_GROUP}/{name}"],
                    slice(None),
                    f"{ACTIVE_GROUP}/{name}",
                    where,
                    per_episode=name in ACTIVE_EPISODE_ARRAYS,
                )
            )
            for name in (*ACTIVE_EPISODE_ARRAYS, *ACTIVE_ROUND_ARRAYS)
        }

    @property
    def scenes(self) -> SceneList:
        """The scene of each episode, parsed on access (``None`` for an episode not done)."""
        return SceneList(self)

    def scene_json(self, k: int) -> str:
        """The scene of episode ``k`` as stored (``Scene.to_json()`` text)."""
        self._check_done(k)
        return str(read_checked(self.group["scenes"], k, "scenes", str(self.path)))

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
        a = self.attrs
        robot, scanner, sim, features = config_objects(
            a["robot"], a["scanner"], a["sim"], a["feature_config"]
        )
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
        If ``path`` is missing, not an afford dataset, of another schema version, or corrupt.
    """
    path = Path(path)
    return Dataset(path, open_group(path, mode="r"))
