"""Model files: arrays and JSON metadata in one ``.npz``, no pickle, checksummed.

The metadata's ``kind`` says which model the file holds: ``"svm"`` (the paper's
:class:`~afford.learning.AffordanceModel`, schema version 2; a file without ``kind``, as
afford 0.2.0's version 1 and the version 2 files before kinds, is one) or ``"hgb"``
(:class:`~afford.learning.BoostedAffordanceModel`, schema version 3, whose members are
:mod:`afford.io.model_trees`'; an afford that reads only versions 1 and 2 refuses it by its
version). Layout of the ``svm`` kind: a single NumPy ``.npz`` (a zip archive of ``.npy``
members, written uncompressed) holding exactly these members, for a model of ``k`` behaviours on
``F`` features:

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

The metadata JSON holds ``format`` ("afford-model"), ``schema_version``, ``kind``, ``created_utc``,
``versions`` (``afford.versions()``), ``n_features_in``, ``single_output`` (fitted on a 1-D
outcome), ``behaviours`` (per behaviour: name, rotation angle, its ``config`` (the
:class:`~afford.learning.LearningConfig` used), ``classes``, whether constant, number
selected; the ``hgb`` kind: a :class:`~afford.learning.BoostingConfig` and its numbers of trees
and nodes), ``learning`` (the model's config), ``feature_config``, ``scanner`` (dicts),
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
import functools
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
from afford.errors import InputError, shorten
from afford.io import model_linear, model_trees
from afford.io.model_schema import check_metadata
from afford.io.npy import NpyHeader, read_npy_header
from afford.learning.boosting import BoostedAffordanceModel
from afford.learning.model import (
    AffordanceModel,
    default_behaviour_names,
    default_rotations_deg,
)
from afford.validation import to_dict

__all__ = [
    "FORMAT",
    "SCHEMA_VERSION",
    "KINDS",
    "READS",
    "SavedModel",
    "save_model",
    "read_model",
    "load_model",
]

FORMAT = "afford-model"
#: The schema version of the paper's model kind (``"svm"``).
SCHEMA_VERSION = 2
#: The model kinds (``afford learn --learner``) and the schema version each is written with.
KINDS = {"svm": SCHEMA_VERSION, "hgb": 3}
#: The schema versions this afford reads.
READS = (1, 2, 3)

MEMBERS = model_linear.MEMBERS

#: Refuse archives that would expand beyond this (a model is a few hundred kB).
MAX_BYTES = 512 * 1024 * 1024


@dataclasses.dataclass(frozen=True)
class SavedModel:
    """What a model file holds.

    Attributes
    ----------
    model : AffordanceModel or BoostedAffordanceModel
        Fitted; predicts bit-identically to the model that was saved.
    provenance : dict
        ``behaviour_names``, ``rotation_deg``, ``robot``, ``training``, ``cv``, ``search``,
        ``learner`` (``kind`` and the model's ``config``).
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


def model_kind(model: Any) -> str:
    """``"hgb"`` for a :class:`BoostedAffordanceModel`, ``"svm"`` otherwise."""
    return "hgb" if isinstance(model, BoostedAffordanceModel) else "svm"


def model_arrays(model: AffordanceModel | BoostedAffordanceModel) -> dict[str, np.ndarray]:
    """The array members of ``model``'s file (all but ``metadata``)."""
    if model_kind(model) == "hgb":
        return model_trees.boosted_arrays(model)
    return model_linear.linear_arrays(model)


def _plain(value: Any) -> Any:
    if value is None or isinstance(value, dict):
        return value
    return to_dict(value)


def save_model(
    model: AffordanceModel | BoostedAffordanceModel,
    path: str | os.PathLike,
    *,
    provenance: dict[str, Any] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write a fitted model to ``path`` atomically (see the module docstring for the layout).

    Parameters
    ----------
    model : AffordanceModel or BoostedAffordanceModel
        A fitted (or loaded) model (its kind: ``"svm"`` or ``"hgb"``).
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
    kind = model_kind(model)

    def details(b: int) -> dict[str, Any]:
        if kind == "hgb":
            return model_trees.boosted_behaviour_info(model.behaviours_[b])
        return {"n_selected": int(model.behaviours_[b].selected.size)}

    metadata: dict[str, Any] = {
        "format": FORMAT,
        "schema_version": KINDS[kind],
        "kind": kind,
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
                **details(b),
            }
            for b in range(k)
        ],
        # The settings fitted with (a model pickled before afford had config_: its config).
        "learning": to_dict(
            getattr(model, "config_", None)
            or getattr(model, "config", None)
            or type(model.behaviour_configs_[0])()
        ),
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
    # What read_model would refuse is refused before it is written.
    try:
        check_metadata(metadata)
    except InputError as error:
        raise InputError(f"model metadata {error.field}", error.value, error.reason) from None
    metadata["checksum"] = {"algorithm": "sha256", "hex": _checksum(metadata, arrays)}
    members = dict(arrays)
    members["metadata"] = np.frombuffer(_canonical(metadata), dtype=np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **members)
    return atomic_write_bytes(path, buffer.getvalue())


def _refuse(path: Path, reason: str) -> InputError:
    return InputError("model", str(path), reason)


def load_model(path: str | os.PathLike) -> AffordanceModel | BoostedAffordanceModel:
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
        if "metadata.npy" not in names:
            raise _refuse(path, "not an afford model file (no metadata member)")
        with np.load(path, allow_pickle=False) as archive:
            metadata = _parse_metadata(path, _read_member(path, archive, "metadata", MEMBERS))
            kinds = _members(metadata)
            expected = {f"{name}.npy" for name in kinds}
            if names != expected:
                missing = sorted(expected - names)
                extra = sorted(names - expected)
                raise _refuse(path, f"unexpected members: missing {missing}, extra {extra}")
            _check_sizes_against_metadata(path, metadata, headers)
            arrays = {
                name: _read_member(path, archive, name, kinds)
                for name in kinds
                if name != "metadata"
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
    # Anyone can recompute the checksum: the content is validated whole, by schema, before
    # anything is built from it.
    try:
        check_metadata(metadata)
    except InputError as error:
        raise _refuse(path, f"metadata {_described(error)}") from None
    return _build(path, metadata, arrays)


def _described(error: InputError) -> str:
    """A nested error as words for another error's reason: ``field: reason (got value)``."""
    return f"{error.field}: {error.reason} (got {shorten(repr(error.value), 60)})"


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
    most = (
        model_trees.most_elements(metadata)
        if metadata.get("kind") == "hgb"
        else model_linear.most_elements(k, n_features)
    )
    for name, limit in most.items():
        header = headers.get(name)
        if header is not None and math.prod(header.shape) > limit:
            raise _refuse(
                path,
                f"member {name!r} has shape {header.shape}: more than {limit} elements for "
                f"{k} behaviours on {n_features} features",
            )


def _members(metadata: dict[str, Any]) -> dict[str, Any]:
    """The members (name: dtype) of the file's kind."""
    return model_trees.MEMBERS if metadata.get("kind") == "hgb" else MEMBERS


def _read_member(path: Path, archive: Any, name: str, members: dict[str, Any]) -> np.ndarray:
    array = archive[name]
    if array.dtype != np.dtype(members[name]) or array.dtype.byteorder not in ("=", "|", "<"):
        raise _refuse(path, f"member {name!r} has dtype {array.dtype}, expected {members[name]}")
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
        reads = ", ".join(str(v) for v in READS[:-1]) + f" and {READS[-1]}"
        raise _refuse(path, f"model schema version {version!r}; this afford reads versions {reads}")
    kind = metadata.get("kind", "svm" if version < 3 else None)
    if not isinstance(kind, str) or kind not in KINDS or KINDS[kind] != max(version, 2):
        known = " and ".join(f"{name!r} (version {v})" for name, v in KINDS.items())
        raise _refuse(
            path, f"model kind {kind!r} in a version {version} file; this afford reads {known}"
        )
    return metadata


def _classes(path: Path, metadata: dict[str, Any], info: dict[str, Any], b: int) -> np.ndarray:
    """The classes of behaviour ``b`` (version 1: 0 fail, 1 success)."""
    if metadata["schema_version"] == 1:
        return np.array([0, 1], dtype=np.int64)
    classes = info.get("classes")
    if not isinstance(classes, list) or len(classes) not in (1, 2):
        raise _refuse(path, f"behaviour {b}: classes must be a list of 1 or 2 labels")
    return np.asarray(classes)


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
    training = metadata.get("training") or {}
    counts = training.get("class_counts")
    if not isinstance(counts, list) or np.shape(counts) != (k, 2):
        raise _refuse(path, f"training.class_counts must be {k} pairs of counts")
    for b, info in enumerate(behaviours_meta):
        if not isinstance(info, dict):
            raise _refuse(path, f"behaviour {b}: metadata disagrees with the arrays")
    single = bool(metadata.get("single_output", False))
    if single and k != 1:
        raise _refuse(path, "single_output with more than one behaviour")
    kind = metadata.get("kind", "svm")
    build = model_trees.build_boosted if kind == "hgb" else model_linear.build_linear
    model = build(
        functools.partial(_refuse, path),
        path,
        metadata,
        arrays,
        n_features=n_features,
        classes=[_classes(path, metadata, info, b) for b, info in enumerate(behaviours_meta)],
        class_counts=np.asarray(counts),
        single_output=single,
    )
    provenance = {
        "behaviour_names": [str(info.get("name")) for info in behaviours_meta],
        "rotation_deg": [info.get("rotation_deg") for info in behaviours_meta],
        "robot": metadata.get("robot"),
        "training": training,
        "cv": metadata.get("cv") or [None] * k,
        "search": metadata.get("search") or [None] * k,
        "learner": {"kind": kind, "config": metadata.get("learning")},
    }
    return SavedModel(model=model, provenance=provenance, metadata=metadata)
