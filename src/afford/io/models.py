"""Model files: arrays and JSON metadata in one ``.npz``, no pickle, checksummed.

Layout (schema version 2; version 1, afford 0.2.0's, is still read): a single NumPy ``.npz``
(a zip archive of ``.npy`` members, written uncompressed) holding exactly these members, for a
model of ``k`` behaviours on ``F`` features:

==========================  =================  ==================================================
member                      dtype, shape       content
==========================  =================  ==================================================
``metadata``                uint8 (bytes,)     UTF-8 JSON (below)
``scaler_min``              float64 (F,)       min-max scaling: ``x * scale + min``
``scaler_scale``            float64 (F,)
``selected``                int64 (S,)         selected feature indices, behaviours concatenated
``selected_offsets``        int64 (k + 1,)     behaviour ``b`` uses ``selected[off[b]:off[b+1]]``
``coef``                    float64 (S,)       SVM weights, aligned with ``selected``
``intercept``               float64 (k,)       SVM biases
``relevance``               float64 (k, F)     ReliefF weights per behaviour
==========================  =================  ==================================================

The metadata JSON holds ``format`` ("afford-model"), ``schema_version``, ``created_utc``,
``versions`` (``afford.versions()``), ``n_features_in``, ``single_output`` (fitted on a 1-D
outcome), ``behaviours`` (per behaviour: name, rotation angle, its ``config`` (the
:class:`~afford.learning.LearningConfig` used), ``classes``, whether constant, number
selected), ``learning`` (the model's config), ``feature_config``, ``scanner`` (dicts),
``robot``, ``training`` (dataset id, size, class counts), ``cv`` and ``search`` (scores and the
search grid per behaviour), and ``checksum``: SHA-256 over the canonical metadata JSON without
the checksum, then, member by member in name order, the name, dtype, shape and raw bytes of
every array. Version 1 differs in the metadata only: seven behaviours with ``n_features`` and
``C`` each (the rest of the settings in ``learning``), no ``classes`` (0 fail, 1 success) and
no ``single_output``.

Loading (:func:`read_model`) opens the archive with ``allow_pickle=False``, parses the JSON with
the standard library, checks the format and schema version, the member set, every dtype and
shape, the checksum, and the content (indices in range and ascending, finite numbers); any
failure raises :class:`afford.errors.InputError` naming the file. Nothing in a model file is ever
executed. The checksum detects corruption and edits; it is not a signature (anyone can recompute
it), and safety does not rest on it: the loader never runs code whatever the bytes are.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import io
import json
import math
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import atomic_write_bytes, check_writable
from afford.errors import InputError
from afford.io.npy import NpyHeader, read_npy_header
from afford.learning.config import LearningConfig
from afford.learning.model import (
    AffordanceModel,
    default_behaviour_names,
    default_rotations_deg,
    from_arrays,
)
from afford.learning.pipeline import BehaviourModel
from afford.validation import from_dict, to_dict

__all__ = [
    "FORMAT",
    "SCHEMA_VERSION",
    "READS",
    "SavedModel",
    "save_model",
    "read_model",
    "load_model",
]

FORMAT = "afford-model"
SCHEMA_VERSION = 2
#: The schema versions this afford reads.
READS = (1, 2)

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

#: Refuse archives that would expand beyond this (a model is a few hundred kB).
MAX_BYTES = 512 * 1024 * 1024


@dataclasses.dataclass(frozen=True)
class SavedModel:
    """What a model file holds.

    Attributes
    ----------
    model : AffordanceModel
        Fitted; predicts bit-identically to the model that was saved.
    provenance : dict
        ``behaviour_names``, ``rotation_deg``, ``robot``, ``training``, ``cv``, ``search``.
    metadata : dict
        The file's whole metadata JSON (versions, creation time, checksum...).
    """

    model: AffordanceModel
    provenance: dict[str, Any]
    metadata: dict[str, Any]


def _canonical(obj: Any) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False).encode("utf-8")


def _checksum(metadata: dict[str, Any], arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    digest.update(b"afford-model\n")
    digest.update(_canonical({k: v for k, v in metadata.items() if k != "checksum"}))
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"\n{name}|{array.dtype.str}|{list(array.shape)}\n".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def model_arrays(model: AffordanceModel) -> dict[str, np.ndarray]:
    """The array members of ``model``'s file (all but ``metadata``)."""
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


def _plain(value: Any) -> Any:
    if value is None or isinstance(value, dict):
        return value
    return to_dict(value)


def save_model(
    model: AffordanceModel,
    path: str | os.PathLike,
    *,
    provenance: dict[str, Any] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write a fitted model to ``path`` atomically (see the module docstring for the layout).

    Parameters
    ----------
    model : AffordanceModel
        A fitted (or loaded) model.
    path : path-like
        Output file; conventionally ``*.npz``.
    provenance : dict, optional
        :attr:`afford.learning.LearnResult.provenance` (or a loaded file's).
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    Path
    """
    from sklearn.utils.validation import check_is_fitted

    from afford import versions

    check_is_fitted(model, "behaviours_")
    path = check_writable(path, overwrite=overwrite, field="model")
    arrays = model_arrays(model)
    k = len(model.behaviours_)
    extra = dict(provenance or {})
    names = extra.get("behaviour_names") or default_behaviour_names(k)
    rotations = extra.get("rotation_deg") or default_rotations_deg(k)
    classes = model.classes_per_behaviour_
    metadata: dict[str, Any] = {
        "format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "versions": versions(),
        "n_features_in": int(model.n_features_in_),
        "single_output": bool(model.single_output_),
        "behaviours": [
            {
                "index": b,
                "name": names[b],
                "rotation_deg": rotations[b],
                "config": to_dict(model.behaviour_configs_[b]),
                "classes": classes[b].tolist(),
                "constant": bool(model.behaviours_[b].constant),
                "n_selected": int(model.behaviours_[b].selected.size),
            }
            for b in range(k)
        ],
        "learning": to_dict(model.config or LearningConfig()),
        "feature_config": _plain(model.feature_config),
        "scanner": _plain(model.scanner),
        "robot": _plain(extra.get("robot")),
        "training": {
            **(extra.get("training") or {}),
            "class_counts": np.asarray(model.class_counts_).tolist(),
        },
        "cv": extra.get("cv") or [None] * k,
        "search": extra.get("search") or [None] * k,
    }
    try:
        _canonical(metadata)
    except (TypeError, ValueError) as error:
        raise InputError(
            "model.metadata", type(error).__name__, f"not JSON-serialisable: {error}"
        ) from None
    metadata["checksum"] = {"algorithm": "sha256", "hex": _checksum(metadata, arrays)}
    members = dict(arrays)
    members["metadata"] = np.frombuffer(_canonical(metadata), dtype=np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **members)
    return atomic_write_bytes(path, buffer.getvalue())


def _refuse(path: Path, reason: str) -> InputError:
    return InputError("model", str(path), reason)


def load_model(path: str | os.PathLike) -> AffordanceModel:
    """The fitted model of a model file (see :func:`read_model`)."""
    return read_model(path).model


def read_model(path: str | os.PathLike) -> SavedModel:
    """Read and validate a model file written by :func:`save_model` (or by afford 0.2.0).

    Raises
    ------
    InputError
        If the file is missing, not an afford model, of another schema version, truncated,
        corrupt, tampered with (checksum) or inconsistent. The message says which.

    Notes
    -----
    A name of :data:`afford.io.pretrained.PACKAGED_MODELS` (``"general"``) with no file of that
    name reads the model that ships with afford.
    """
    from afford.io.pretrained import model_path

    path = model_path(path)
    if not path.is_file():
        raise _refuse(path, "no such model file")
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            total = sum(info.file_size for info in infos)
            names = {info.filename for info in infos}
            if total > MAX_BYTES:
                raise _refuse(path, f"archive expands to {total} bytes: not a model file")
            # Every header is read before any array: numpy allocates what a header claims.
            headers = {
                info.filename.removesuffix(".npy"): _member_header(path, archive, info)
                for info in infos
                if info.filename.endswith(".npy")
            }
        expected = {f"{name}.npy" for name in MEMBERS}
        if "metadata.npy" not in names:
            raise _refuse(path, "not an afford model file (no metadata member)")
        with np.load(path, allow_pickle=False) as archive:
            metadata = _parse_metadata(path, _read_member(path, archive, "metadata"))
            if names != expected:
                missing = sorted(expected - names)
                extra = sorted(names - expected)
                raise _refuse(path, f"unexpected members: missing {missing}, extra {extra}")
            _check_sizes_against_metadata(path, metadata, headers)
            arrays = {
                name: _read_member(path, archive, name) for name in MEMBERS if name != "metadata"
            }
    except InputError:
        raise
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, KeyError) as error:
        raise _refuse(
            path, f"unreadable (truncated or corrupt?): {type(error).__name__}: {error}"
        ) from None

    checksum = metadata.get("checksum")
    if not isinstance(checksum, dict) or checksum.get("algorithm") != "sha256":
        raise _refuse(path, "metadata has no sha256 checksum")
    if _checksum(metadata, arrays) != checksum.get("hex"):
        raise _refuse(path, "checksum mismatch: the file was modified or corrupted")
    return _build(path, metadata, arrays)


def _member_header(path: Path, archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> NpyHeader:
    """The ``.npy`` header of one member, refused unless its data fills the member exactly."""
    name = info.filename.removesuffix(".npy")
    try:
        with archive.open(info) as handle:
            header = read_npy_header(handle)
    except ValueError as error:
        raise _refuse(path, f"member {name!r} is not a .npy array ({error})") from None
    if header.dtype.hasobject:
        raise _refuse(path, f"member {name!r} holds Python objects")
    if header.offset + header.nbytes != info.file_size:
        raise _refuse(
            path,
            f"member {name!r} claims shape {header.shape} ({header.nbytes} bytes) but holds "
            f"{max(info.file_size - header.offset, 0)} bytes",
        )
    return header


def _check_sizes_against_metadata(
    path: Path, metadata: dict[str, Any], headers: dict[str, NpyHeader]
) -> None:
    """Refuse an array member larger than the metadata's model of ``k`` behaviours on ``F``
    features allows, before it is read (the exact shapes are checked after the checksum)."""
    n_features, behaviours = metadata.get("n_features_in"), metadata.get("behaviours")
    if isinstance(n_features, bool) or not isinstance(n_features, int) or n_features < 1:
        return  # refused by name after the checksum
    if not isinstance(behaviours, list):
        return
    k = len(behaviours)
    most = {
        "scaler_min": n_features,
        "scaler_scale": n_features,
        "selected": k * n_features,
        "coef": k * n_features,
        "selected_offsets": k + 1,
        "intercept": k,
        "relevance": k * n_features,
    }
    for name, limit in most.items():
        header = headers.get(name)
        if header is not None and math.prod(header.shape) > limit:
            raise _refuse(
                path,
                f"member {name!r} has shape {header.shape}: more than {limit} elements for "
                f"{k} behaviours on {n_features} features",
            )


def _read_member(path: Path, archive: Any, name: str) -> np.ndarray:
    array = archive[name]
    if array.dtype != np.dtype(MEMBERS[name]) or array.dtype.byteorder not in ("=", "|", "<"):
        raise _refuse(path, f"member {name!r} has dtype {array.dtype}, expected {MEMBERS[name]}")
    return array


def _no_constant(name: str) -> Any:
    raise ValueError(f"holds {name}, which is not a JSON number")


def _parse_metadata(path: Path, raw: np.ndarray) -> dict[str, Any]:
    if raw.ndim != 1:
        raise _refuse(path, "metadata member is not a byte string")
    try:
        metadata = json.loads(raw.tobytes().decode("utf-8"), parse_constant=_no_constant)
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise _refuse(path, f"metadata is not valid JSON: {error}") from None
    except RecursionError:
        raise _refuse(path, "metadata is not valid JSON: nested too deeply") from None
    except ValueError as error:  # NaN or Infinity, which afford never writes
        raise _refuse(path, f"metadata is not valid JSON: {error}") from None
    if not isinstance(metadata, dict) or metadata.get("format") != FORMAT:
        raise _refuse(path, "not an afford model file (format tag missing)")
    try:
        _canonical(metadata)  # what the checksum hashes: it must be writable back as JSON
    except (RecursionError, ValueError, TypeError):
        raise _refuse(path, "metadata is not valid JSON: nested too deeply") from None
    version = metadata.get("schema_version")
    if isinstance(version, bool) or version not in READS:
        reads = " and ".join(str(v) for v in READS)
        raise _refuse(path, f"model schema version {version!r}; this afford reads versions {reads}")
    return metadata


def _behaviour_settings(
    path: Path, metadata: dict[str, Any], info: dict[str, Any], b: int
) -> tuple[LearningConfig, np.ndarray]:
    """The config and the classes of behaviour ``b`` from its metadata (either version)."""
    where = f"{path}: behaviours[{b}]"
    try:
        if metadata["schema_version"] == 1:
            learning = metadata.get("learning") or {}
            settings = {key: learning[key] for key in learning if key != "n_features"}
            config = from_dict(
                LearningConfig,
                {**settings, "n_relevant": info.get("n_features"), "C": info.get("C")},
                where=where,
            )
            return config, np.array([0, 1], dtype=np.int64)
        config = from_dict(LearningConfig, info.get("config"), where=f"{where}.config")
    except InputError as error:
        raise _refuse(path, f"behaviour {b}: bad settings ({error})") from None
    classes = info.get("classes")
    if not isinstance(classes, list) or len(classes) not in (1, 2):
        raise _refuse(path, f"behaviour {b}: classes must be a list of 1 or 2 labels")
    return config, np.asarray(classes)


def _build(path: Path, metadata: dict[str, Any], arrays: dict[str, np.ndarray]) -> SavedModel:
    n_features = metadata.get("n_features_in")
    if isinstance(n_features, bool) or not isinstance(n_features, int) or n_features < 1:
        raise _refuse(path, f"metadata n_features_in is {n_features!r}")
    behaviours_meta = metadata.get("behaviours")
    if not isinstance(behaviours_meta, list) or not behaviours_meta:
        raise _refuse(path, "metadata must describe the behaviours")
    if metadata["schema_version"] == 1 and len(behaviours_meta) != 7:
        raise _refuse(path, "a version 1 model file describes 7 behaviours")
    k = len(behaviours_meta)
    shapes = {
        "scaler_min": (n_features,),
        "scaler_scale": (n_features,),
        "selected_offsets": (k + 1,),
        "intercept": (k,),
        "relevance": (k, n_features),
    }
    for name, shape in shapes.items():
        if arrays[name].shape != shape:
            raise _refuse(path, f"member {name!r} has shape {arrays[name].shape}, expected {shape}")
    offsets, selected, coef = arrays["selected_offsets"], arrays["selected"], arrays["coef"]
    if selected.ndim != 1 or coef.shape != selected.shape:
        raise _refuse(path, "selected and coef must be 1-D arrays of one length")
    if offsets[0] != 0 or offsets[-1] != selected.size or np.any(np.diff(offsets) < 0):
        raise _refuse(path, "selected_offsets are inconsistent")
    for name in ("scaler_min", "scaler_scale", "coef", "intercept", "relevance"):
        if not np.isfinite(arrays[name]).all():
            raise _refuse(path, f"member {name!r} holds NaN or infinity")
    training = metadata.get("training") or {}
    counts = training.get("class_counts")
    if not isinstance(counts, list) or np.shape(counts) != (k, 2):
        raise _refuse(path, f"training.class_counts must be {k} pairs of counts")

    behaviours, configs, classes = [], [], []
    scaler_min, scaler_scale = arrays["scaler_min"].copy(), arrays["scaler_scale"].copy()
    for b in range(k):
        idx = selected[offsets[b] : offsets[b + 1]].copy()
        if idx.size and (idx[0] < 0 or idx[-1] >= n_features or np.any(np.diff(idx) <= 0)):
            raise _refuse(path, f"behaviour {b}: selected indices out of range or not ascending")
        info = behaviours_meta[b]
        if not isinstance(info, dict) or info.get("n_selected") != idx.size:
            raise _refuse(path, f"behaviour {b}: metadata disagrees with the arrays")
        config, labels = _behaviour_settings(path, metadata, info, b)
        configs.append(config)
        classes.append(labels)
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
    single = bool(metadata.get("single_output", False))
    if single and k != 1:
        raise _refuse(path, "single_output with more than one behaviour")
    try:
        learning = metadata.get("learning") or {}
        config = None
        if metadata["schema_version"] >= 2:
            config = from_dict(LearningConfig, learning, where="learning")
    except InputError as error:
        raise _refuse(path, f"bad learning settings ({error})") from None
    model = from_arrays(
        behaviours,
        classes=classes,
        single_output=single,
        configs=configs,
        class_counts=np.asarray(counts),
        scaler_min=scaler_min,
        scaler_scale=scaler_scale,
        config=config,
        feature_config=metadata.get("feature_config"),
        scanner=metadata.get("scanner"),
    )
    provenance = {
        "behaviour_names": [str(info.get("name")) for info in behaviours_meta],
        "rotation_deg": [info.get("rotation_deg") for info in behaviours_meta],
        "robot": metadata.get("robot"),
        "training": training,
        "cv": metadata.get("cv") or [None] * k,
        "search": metadata.get("search") or [None] * k,
    }
    return SavedModel(model=model, provenance=provenance, metadata=metadata)
