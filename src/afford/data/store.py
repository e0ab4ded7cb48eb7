"""Writing an exploration dataset: the exploration's resumable machinery.

The format (the arrays, their dtypes and fill values, the marker and schema version) belongs
to :mod:`afford.io.datasets`, which reads it; this module creates datasets in that format and
fills them block by block, for :func:`afford.data.explore`. See ``docs/dataset.md``.

Every array is chunked along episodes by the run's block size, so one block of episodes is one
chunk of each array and is written by exactly one writer. A block's ``done`` marks are written
after all its other chunks. Every file is written durably: to a
temporary file that is fsynced, renamed into place, and its directory fsynced
(:mod:`afford.data.durable`). So a crash, a
kill or a power cut leaves either a block whose ``done`` chunk was never written (it is redone
on resume) or a whole block.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import errno
import fcntl
import hashlib
import json
import os
import shutil
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import check_folder_writable
from afford.data.records import EPISODE_SEED_RULE, EpisodeRecord, RunConfig
from afford.errors import InputError
from afford.io.datasets import (
    EPISODE_ARRAYS,
    FORMAT,
    RANGE_IMAGE_DTYPE,
    SCHEMA_VERSION,
    is_afford_dataset,
    open_group,
    read_array,
)


def open_for_writing(path: str | os.PathLike) -> Any:
    """The validated dataset group at ``path``, open for writing, every file written durably
    (:class:`afford.data.durable.DurableLocalStore`)."""
    from afford.data.durable import DurableLocalStore

    return open_group(path, mode="r+", store=DurableLocalStore(str(path)))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Layout:
    """Shapes and axis names of a dataset's arrays, besides the number of episodes."""

    image_shape: tuple[int, int]
    n_features: int
    behaviour_names: tuple[str, ...]
    effect_names: tuple[str, ...]

    @classmethod
    def from_record(
        cls,
        record: EpisodeRecord,
        *,
        behaviour_names: Sequence[str] | None = None,
        effect_names: Sequence[str] | None = None,
    ) -> Layout:
        """The layout of a dataset holding episodes like ``record``."""
        n_behaviours, n_effects = np.shape(record.effects)
        if np.shape(record.outcomes) != (n_behaviours,):
            raise ValueError(
                f"outcomes shape {np.shape(record.outcomes)} does not match effects "
                f"shape {np.shape(record.effects)}"
            )
        behaviours = tuple(behaviour_names or (f"b{i}" for i in range(n_behaviours)))
        effects = tuple(effect_names or (f"effect_{i}" for i in range(n_effects)))
        if len(behaviours) != n_behaviours or len(effects) != n_effects:
            raise ValueError("behaviour or effect names do not match the episode's arrays")
        return cls(
            image_shape=tuple(np.shape(record.range_image)),
            n_features=int(np.size(record.features)),
            behaviour_names=behaviours,
            effect_names=effects,
        )


def dataset_id(run: RunConfig) -> str:
    """A short hash of what the data depend on: configs, seed and number of episodes."""
    identity = {"format": FORMAT, "schema_version": SCHEMA_VERSION, **run.identity()}
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _shapes(n: int, layout: Layout) -> dict[str, tuple[tuple[int, ...], Any]]:
    n_b, n_e = len(layout.behaviour_names), len(layout.effect_names)
    return {
        "range_images": ((n, *layout.image_shape), RANGE_IMAGE_DTYPE),
        "features": ((n, layout.n_features), np.dtype("float32")),
        "outcomes": ((n, n_b), np.dtype("int8")),
        "effects": ((n, n_b, n_e), np.dtype("float32")),
        "episode_seed": ((n,), np.dtype("uint64")),
        "scenes": ((n,), str),
        "done": ((n,), np.dtype("bool")),
    }


def _compressors(name: str) -> tuple[Any, ...]:
    """The bytes-to-bytes codecs of array ``name``: its compressor, then a CRC32C checksum.

    The checksum (zarr v3's ``crc32c`` codec, 4 bytes a chunk) is computed over the compressed
    bytes, so a flipped bit anywhere in a chunk file fails the read instead of decoding into
    wrong values; the values themselves are stored exactly as without it.
    """
    import zarr

    if name == "range_images":
        # Bit shuffle groups the exponent and high mantissa bits of neighbouring ranges: ~175 kB
        # an episode against ~210 kB with zarr's default zstd (docs/benchmarks.md).
        compressor = zarr.codecs.BloscCodec(cname="zstd", clevel=3, shuffle="bitshuffle")
    else:
        # Features, effects and the rest: zarr's default (zstd level 0) does best on them.
        compressor = zarr.codecs.ZstdCodec(level=0, checksum=False)
    return (compressor, zarr.codecs.Crc32cCodec())


def make_attrs(run: RunConfig, layout: Layout, *, versions: dict[str, str]) -> dict[str, Any]:
    """The root attributes of a new dataset."""
    return {
        "afford_format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "dataset_id": dataset_id(run),
        "sampler": run.sampler,
        "params": run.params,
        "seed": run.seed,
        "n_episodes": run.n_episodes,
        "block_size": run.block_size,
        "episode_seed_rule": EPISODE_SEED_RULE,
        "robot": run.robot,
        "scanner": run.scanner,
        "sim": run.sim,
        "feature_config": run.features,
        "behaviour_names": list(layout.behaviour_names),
        "effect_names": list(layout.effect_names),
        "range_image_dtype": RANGE_IMAGE_DTYPE.name,
        "outcome_codes": {"1": "success", "0": "fail", "-1": "not done"},
        "versions": versions,
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        # Only a strategy other than random adds its settings: a random run's attributes are
        # Algorithm 1's, as they were before strategies existed.
        **({} if run.exploration is None else {"exploration": run.exploration}),
    }


#: An extra array of a strategy: its shape, dtype, chunks, fill value and dimension names.
ArraySpec = tuple[tuple[int, ...], Any, tuple[int, ...], Any, tuple[str, ...]]


def create_store(
    path: Path,
    run: RunConfig,
    layout: Layout,
    attrs: dict[str, Any],
    extra_arrays: dict[str, ArraySpec] | None = None,
) -> None:
    """Create an empty dataset at ``path`` (which must not exist), all at once.

    The skeleton (attributes and every array's metadata) is built in a hidden folder beside
    ``path`` and renamed into place, so ``path`` is either absent or a complete dataset.
    ``extra_arrays`` (path in the group -> :data:`ArraySpec`) are a strategy's own arrays
    (active exploration's ``active/...``), created in the same skeleton.
    """
    import zarr

    from afford._files import move_folder_into_place
    from afford.data.durable import DurableLocalStore
    from afford.data.preflight import creating_name

    # Its name holds this host and process: a rerun clears it if a kill -9 leaves it behind.
    tmp = path.parent / creating_name(path)
    try:
        tmp.mkdir()
        group = zarr.create_group(
            store=DurableLocalStore(str(tmp)), attributes=attrs, zarr_format=3
        )
        block = run.block_size
        for name, (shape, dtype) in _shapes(run.n_episodes, layout).items():
            dims, fill = EPISODE_ARRAYS[name]
            chunks = (block, *shape[1:])
            group.create_array(
                name,
                shape=shape,
                chunks=chunks,
                dtype=dtype,
                fill_value=fill,
                compressors=_compressors(name),
                dimension_names=dims,
            )
        for name, values in (
            ("behaviour", layout.behaviour_names),
            ("effect", layout.effect_names),
        ):
            coord = group.create_array(
                name,
                shape=(len(values),),
                dtype=str,
                compressors=_compressors(name),
                dimension_names=(name,),
            )
            coord[:] = np.array(values, dtype=object).astype(str)
        for name, (shape, dtype, chunks, fill, dims) in (extra_arrays or {}).items():
            group.create_array(
                name,
                shape=shape,
                chunks=chunks,
                dtype=dtype,
                fill_value=fill,
                compressors=_compressors(name),
                dimension_names=dims,
            )
        # Every file and folder of the skeleton is durable (DurableLocalStore); now its name.
        move_folder_into_place(tmp, path)
    except OSError as error:
        if error.errno in (errno.EEXIST, errno.ENOTEMPTY):
            raise InputError(
                "--out", str(path), "appeared while the dataset was being created"
            ) from None
        raise
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def run_config_from_attrs(attrs: dict[str, Any]) -> RunConfig:
    """The :class:`RunConfig` a dataset was written with."""
    return RunConfig(
        sampler=attrs["sampler"],
        params=attrs["params"],
        seed=attrs["seed"],
        n_episodes=attrs["n_episodes"],
        block_size=attrs["block_size"],
        robot=attrs["robot"],
        scanner=attrs["scanner"],
        sim=attrs["sim"],
        features=attrs["feature_config"],
        exploration=attrs.get("exploration"),
    )


def block_done(group: Any, run: RunConfig) -> np.ndarray:
    """Per block, whether all its episodes are done; shape (n_blocks,), bool."""
    done = read_array(group, "done", str(group.store_path)).astype(bool)
    blocks = [run.block_range(b) for b in range(run.n_blocks)]
    return np.array([done[r.start : r.stop].all() for r in blocks], dtype=bool)


def pack_block(run: RunConfig, block: int, records: Sequence[EpisodeRecord]) -> dict[str, Any]:
    """Stack one block's records into its chunks, in storage dtypes.

    A strategy's per-episode values (:attr:`EpisodeRecord.extras`) go under ``"extras"``,
    stacked in the dtype of their first value.
    """
    indices = list(run.block_range(block))
    if [r.index for r in records] != indices:
        raise ValueError(
            f"block {block} needs episodes {indices}, got {[r.index for r in records]}"
        )
    extras = {name: np.array([r.extras[name] for r in records]) for name in records[0].extras}
    return {
        "extras": extras,
        "block": block,
        "range_images": np.stack([r.range_image for r in records]).astype(RANGE_IMAGE_DTYPE),
        "features": np.stack([r.features for r in records]).astype(np.float32),
        "outcomes": np.stack([r.outcomes for r in records]).astype(np.int8),
        "effects": np.stack([r.effects for r in records]).astype(np.float32),
        "episode_seed": np.array([r.episode_seed for r in records], dtype=np.uint64),
        "scenes": np.array([r.scene_json for r in records], dtype=object).astype(str),
    }


#: The order in which a block's chunks are written; ``done`` always comes last.
WRITE_ORDER = ("range_images", "features", "outcomes", "effects", "episode_seed", "scenes")


def write_block(group: Any, run: RunConfig, packed: dict[str, Any]) -> None:
    """Write one packed block into ``group``, then its ``done`` marks."""
    episodes = run.block_range(packed["block"])
    where = slice(episodes.start, episodes.stop)
    for name in WRITE_ORDER:
        target = group[name]
        data = packed[name]
        if data.shape[1:] != target.shape[1:]:
            raise ValueError(
                f"block {packed['block']}: {name} shape {data.shape} does not fit "
                f"the dataset's {target.shape}"
            )
        target[where] = data
    for name, data in packed.get("extras", {}).items():
        target = group[name]
        target[where] = data.astype(target.dtype)
    group["done"][where] = np.ones(len(episodes), dtype=bool)


@contextlib.contextmanager
def writer_lock(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on the dataset so two runs never write it at once.

    The lock is an advisory ``flock`` on the root ``zarr.json`` (never rewritten after
    creation), so no extra file is left in the store.
    """
    handle = open(path / "zarr.json", "rb")  # noqa: SIM115 - held for the with-block
    try:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(
                "--out", str(path), "is being written by another afford process"
            ) from None
        yield
    finally:
        handle.close()


def remove_partial_writes(path: Path) -> int:
    """Delete the temporary files of chunk writes that a killed writer left behind.

    A chunk is written to ``<key>.<hex>.partial`` and renamed into place (as
    :func:`afford.data.durable.durable_write` and zarr's own local store do); a kill in between
    leaves that file. Only called under :func:`writer_lock`, when no other writer can be in the
    middle of a write. Returns the number of files removed.
    """
    removed = 0
    for stale in path.rglob("*.partial"):
        if stale.is_file():
            stale.unlink()
            removed += 1
    return removed


def foreign_dataset(path: Path) -> str | None:
    """None if the folder ``path`` is an afford dataset and holds nothing else; else why not.

    An afford dataset carries the marker attribute (:func:`afford.io.datasets.is_afford_dataset`)
    and holds only its root ``zarr.json``, zarr nodes (folders with their own ``zarr.json``) and
    the ``.partial`` files of interrupted writes: a file or folder the user put in it is never
    deleted.
    """
    from afford.data.durable import PARTIAL_SUFFIX

    if not is_afford_dataset(path):
        return "exists and is not an afford dataset"
    extra = sorted(
        entry.name
        for entry in os.scandir(path)
        if not (
            entry.name == "zarr.json"
            or entry.name.endswith(PARTIAL_SUFFIX)
            or (entry.is_dir(follow_symlinks=False) and Path(entry.path, "zarr.json").is_file())
        )
    )
    if extra:
        shown = ", ".join(extra[:3]) + (", ..." if len(extra) > 3 else "")
        return f"holds {shown}, which afford did not write"
    return None


def check_new_dataset_path(path: Path, *, overwrite: bool) -> None:
    """Refuse a new dataset at ``path`` unless it is free, or an afford dataset to replace.

    Raises
    ------
    InputError
        ``path`` is a symbolic link (never followed nor renamed), ``.``, a file, FIFO or device;
        it exists and ``overwrite`` is false; it is a folder that is not an afford dataset or
        holds files afford did not write; or its folder does not exist.
    """
    check_folder_writable(
        path,
        overwrite=overwrite,
        foreign=foreign_dataset,
        what="an afford dataset",
        exists_hint="pass --resume to continue it or --overwrite to replace it",
    )


def remove_dataset(path: Path) -> None:
    """Delete a dataset directory that is verifiably an afford dataset, and only that.

    Checked again here (:func:`check_new_dataset_path`): the run's first episode ran since the
    first check. It is first renamed to a hidden name beside itself (atomic), so a kill during
    the deletion never leaves a half-deleted directory at ``path``. That name holds this host
    and process (:func:`afford.data.preflight.deleting_name`): what a kill leaves there, a later
    run clears (:func:`afford.data.preflight.remove_stale_deleting`).
    """
    from afford.data.preflight import deleting_name

    check_new_dataset_path(path, overwrite=True)
    trash = path.parent / deleting_name(path)
    with writer_lock(path):  # not while a run is writing it
        os.rename(path, trash)
    shutil.rmtree(trash)
