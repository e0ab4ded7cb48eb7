"""Safe model files: arrays and JSON metadata in one ``.npz``, no pickle, checksummed.

Layout (schema version 1): a single NumPy ``.npz`` (a zip archive of ``.npy`` members, written
uncompressed) holding exactly these members:

==========================  =================  ==================================================
member                      dtype, shape       content
==========================  =================  ==================================================
``metadata``                uint8 (bytes,)     UTF-8 JSON (below)
``scaler_min``              float64 (F,)       min-max scaling: ``x * scale + min``
``scaler_scale``            float64 (F,)
``selected``                int64 (S,)         selected feature indices, behaviours concatenated
``selected_offsets``        int64 (8,)         behaviour ``b`` uses ``selected[off[b]:off[b+1]]``
``coef``                    float64 (S,)       SVM weights, aligned with ``selected``
``intercept``               float64 (7,)       SVM biases
``relevance``               float64 (7, F)     ReliefF weights per behaviour
==========================  =================  ==================================================

The metadata JSON holds ``format`` ("afford-model"), ``schema_version``, ``created_utc``,
``versions`` (``afford.versions()``), ``n_features_in``, ``behaviours`` (name, rotation angle,
``n_features`` and ``C`` used, whether constant), ``learning`` (solver, ReliefF settings, seed),
``feature_config``, ``robot``, ``scanner`` (dicts), ``training`` (dataset id, size, class counts),
``cv`` and ``search`` (cross-validation scores and hyper-parameter search results per behaviour),
and ``checksum``: SHA-256 over the canonical metadata JSON without the checksum, then, member by
member in name order, the name, dtype, shape and raw bytes of every array.

Loading (:func:`load_model`) opens the archive with ``allow_pickle=False``, parses the JSON with
the standard library, checks the format and schema version, the member set, every dtype and
shape, the checksum, and the content (indices in range and ascending, finite numbers); any
failure raises :class:`afford.errors.InputError` naming the file. Nothing in a model file is ever
executed. The checksum detects corruption and edits; it is not a signature (anyone can recompute
it), and safety does not rest on it: the loader never runs code whatever the bytes are.
"""

from __future__ import annotations

import datetime
import hashlib
import io
import json
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import atomic_write_bytes, check_writable
from afford.errors import InputError
from afford.learning.model import (
    BEHAVIOUR_ANGLES_DEG,
    N_BEHAVIOURS,
    AffordanceModel,
    BehaviourModel,
    behaviour_names,
)

__all__ = ["SCHEMA_VERSION", "FORMAT", "save_model", "load_model"]

FORMAT = "afford-model"
SCHEMA_VERSION = 1

_MEMBERS = {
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
_MAX_BYTES = 512 * 1024 * 1024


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


def _arrays(model: AffordanceModel) -> dict[str, np.ndarray]:
    sizes = [b.selected.size for b in model.behaviours_]
    return {
        "scaler_min": np.asarray(model.scaler_min_, np.float64),
        "scaler_scale": np.asarray(model.scaler_scale_, np.float64),
        "selected": np.concatenate([b.selected for b in model.behaviours_]).astype(np.int64),
        "selected_offsets": np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        "coef": np.concatenate([b.coef for b in model.behaviours_]).astype(np.float64),
        "intercept": np.array([b.intercept for b in model.behaviours_], np.float64),
        "relevance": np.stack([b.relevance for b in model.behaviours_]).astype(np.float64),
    }


def save_model(model: AffordanceModel, path: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Write a fitted model to ``path`` atomically (see the module docstring for the layout).

    Parameters
    ----------
    model : AffordanceModel
        A fitted (or loaded) model.
    path : path-like
        Output file; conventionally ``*.npz``.
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    Path
    """
    from afford import versions

    model._check_fitted()
    path = check_writable(path, overwrite=overwrite, field="model")
    arrays = _arrays(model)
    meta = dict(getattr(model, "metadata_", {}) or {})
    names = meta.get("behaviour_names") or behaviour_names()
    metadata: dict[str, Any] = {
        "format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "versions": versions(),
        "n_features_in": int(model.n_features_in_),
        "behaviours": [
            {
                "index": b,
                "name": names[b],
                "rotation_deg": BEHAVIOUR_ANGLES_DEG[b],
                "n_features": model.params_[b]["n_features"],
                "C": model.params_[b]["C"],
                "constant": bool(model.params_[b]["constant"]),
                "n_selected": int(model.behaviours_[b].selected.size),
            }
            for b in range(N_BEHAVIOURS)
        ],
        "learning": meta.get("learning"),
        "feature_config": meta.get("feature_config"),
        "robot": meta.get("robot"),
        "scanner": meta.get("scanner"),
        "training": meta.get("training"),
        "cv": meta.get("cv", [None] * N_BEHAVIOURS),
        "search": meta.get("search", [None] * N_BEHAVIOURS),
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
    """Read and validate a model file written by :func:`save_model`.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    AffordanceModel
        Fitted; predicts bit-identically to the model that was saved.

    Raises
    ------
    InputError
        If the file is missing, not an afford model, of another schema version, truncated,
        corrupt, tampered with (checksum) or inconsistent. The message says which.
    """
    path = Path(path)
    if not path.is_file():
        raise _refuse(path, "no such model file")
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            total = sum(info.file_size for info in infos)
            names = {info.filename for info in infos}
        if total > _MAX_BYTES:
            raise _refuse(path, f"archive expands to {total} bytes: not a model file")
        expected = {f"{name}.npy" for name in _MEMBERS}
        if "metadata.npy" not in names:
            raise _refuse(path, "not an afford model file (no metadata member)")
        with np.load(path, allow_pickle=False) as archive:
            raw_meta = _read_member(path, archive, "metadata")
            metadata = _parse_metadata(path, raw_meta)
            if names != expected:
                missing = sorted(expected - names)
                extra = sorted(names - expected)
                raise _refuse(path, f"unexpected members: missing {missing}, extra {extra}")
            arrays = {
                name: _read_member(path, archive, name) for name in _MEMBERS if name != "metadata"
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


def _read_member(path: Path, archive: Any, name: str) -> np.ndarray:
    array = archive[name]
    if array.dtype != np.dtype(_MEMBERS[name]) or array.dtype.byteorder not in ("=", "|", "<"):
        raise _refuse(path, f"member {name!r} has dtype {array.dtype}, expected {_MEMBERS[name]}")
    return array


def _parse_metadata(path: Path, raw: np.ndarray) -> dict[str, Any]:
    if raw.ndim != 1:
        raise _refuse(path, "metadata member is not a byte string")
    try:
        metadata = json.loads(raw.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        raise _refuse(path, f"metadata is not valid JSON: {error}") from None
    if not isinstance(metadata, dict) or metadata.get("format") != FORMAT:
        raise _refuse(path, "not an afford model file (format tag missing)")
    version = metadata.get("schema_version")
    if version != SCHEMA_VERSION:
        raise _refuse(
            path, f"model schema version {version!r}; this afford reads version {SCHEMA_VERSION}"
        )
    return metadata


def _build(path: Path, metadata: dict[str, Any], arrays: dict[str, np.ndarray]) -> AffordanceModel:
    n_features = metadata.get("n_features_in")
    if isinstance(n_features, bool) or not isinstance(n_features, int) or n_features < 1:
        raise _refuse(path, f"metadata n_features_in is {n_features!r}")
    shapes = {
        "scaler_min": (n_features,),
        "scaler_scale": (n_features,),
        "selected_offsets": (N_BEHAVIOURS + 1,),
        "intercept": (N_BEHAVIOURS,),
        "relevance": (N_BEHAVIOURS, n_features),
    }
    for name, shape in shapes.items():
        if arrays[name].shape != shape:
            raise _refuse(path, f"member {name!r} has shape {arrays[name].shape}, expected {shape}")
    offsets = arrays["selected_offsets"]
    selected = arrays["selected"]
    coef = arrays["coef"]
    if selected.ndim != 1 or coef.shape != selected.shape:
        raise _refuse(path, "selected and coef must be 1-D arrays of one length")
    if offsets[0] != 0 or offsets[-1] != selected.size or np.any(np.diff(offsets) < 0):
        raise _refuse(path, "selected_offsets are inconsistent")
    for name in ("scaler_min", "scaler_scale", "coef", "intercept", "relevance"):
        if not np.isfinite(arrays[name]).all():
            raise _refuse(path, f"member {name!r} holds NaN or infinity")
    behaviours_meta = metadata.get("behaviours")
    if not isinstance(behaviours_meta, list) or len(behaviours_meta) != N_BEHAVIOURS:
        raise _refuse(path, "metadata must describe 7 behaviours")

    model = AffordanceModel()
    learning = metadata.get("learning") or {}
    for key in ("solver", "threshold", "n_iterations", "n_neighbors", "random_state"):
        if key in learning:
            setattr(model, key, learning[key])
    behaviours = []
    params = []
    for b in range(N_BEHAVIOURS):
        idx = selected[offsets[b] : offsets[b + 1]]
        if idx.size and (idx[0] < 0 or idx[-1] >= n_features or np.any(np.diff(idx) <= 0)):
            raise _refuse(path, f"behaviour {b}: selected indices out of range or not ascending")
        info = behaviours_meta[b]
        if not isinstance(info, dict) or info.get("n_selected") != idx.size:
            raise _refuse(path, f"behaviour {b}: metadata disagrees with the arrays")
        behaviours.append(
            BehaviourModel(
                selected=idx.copy(),
                coef=coef[offsets[b] : offsets[b + 1]].copy(),
                intercept=float(arrays["intercept"][b]),
                relevance=arrays["relevance"][b].copy(),
            )
        )
        params.append(
            {
                "n_features": info.get("n_features"),
                "C": info.get("C"),
                "constant": bool(info.get("constant")),
            }
        )
    model.n_features = [p["n_features"] for p in params]
    model.C = [p["C"] for p in params]
    model.behaviours_ = behaviours
    model.params_ = params
    model.n_features_in_ = n_features
    model.scaler_min_ = arrays["scaler_min"].copy()
    model.scaler_scale_ = arrays["scaler_scale"].copy()
    model.metadata_ = {
        key: metadata.get(key)
        for key in ("feature_config", "robot", "scanner", "training", "learning", "cv", "search")
    }
    model.metadata_["behaviour_names"] = [str(info.get("name")) for info in behaviours_meta]
    model.file_metadata_ = metadata
    return model
