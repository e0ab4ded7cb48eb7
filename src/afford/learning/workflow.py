"""The library functions behind ``afford learn``, ``afford evaluate`` and ``afford predict``.

Each reads files (an exploration dataset through :func:`afford.data.open_dataset`, a model file,
a range image), does one job and returns a JSON-serialisable dict for the CLI to print.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import check_writable
from afford.errors import InputError
from afford.learning.evaluation import cross_validate, evaluate_model, summarise
from afford.learning.model import (
    BEHAVIOUR_ANGLES_DEG,
    DEFAULT_C,
    DEFAULT_N_FEATURES,
    DEFAULT_SOLVER,
    N_BEHAVIOURS,
    AffordanceModel,
    behaviour_names,
    search_behaviour,
)
from afford.learning.modelfile import load_model, save_model
from afford.learning.relieff import DEFAULT_N_ITERATIONS, DEFAULT_N_NEIGHBORS

__all__ = [
    "learn",
    "evaluate",
    "predict",
    "load_training_data",
    "render_learn",
    "render_evaluate",
    "render_predict",
]

#: Fewest done episodes ``learn`` accepts (5-fold cross-validation needs a few per class).
MIN_EPISODES = 10


def load_training_data(dataset_path: str | os.PathLike) -> dict[str, Any]:
    """Features, outcomes and metadata of a dataset's done episodes.

    Returns
    -------
    dict
        ``X`` (n, F) float32, ``Y`` (n, 7) int8 0/1, ``attrs`` (the dataset's attributes),
        ``n_total`` (episodes the dataset holds room for).

    Raises
    ------
    InputError
        If the dataset cannot be opened, or holds outcomes other than 0/1 in done episodes.
    """
    from afford.data import open_dataset

    dataset = open_dataset(dataset_path)
    done = np.asarray(dataset.done, dtype=bool)
    X = np.asarray(dataset.features)[done]
    Y = np.asarray(dataset.outcomes)[done]
    if Y.ndim != 2 or Y.shape[1] != N_BEHAVIOURS:
        raise InputError("dataset", str(dataset_path), f"outcomes of shape {Y.shape}")
    if Y.size and not np.isin(Y, (0, 1)).all():
        raise InputError("dataset", str(dataset_path), "done episodes hold outcomes other than 0/1")
    if X.size and not np.isfinite(X).all():
        raise InputError("dataset", str(dataset_path), "done episodes hold non-finite features")
    return {"X": X, "Y": Y.astype(np.int8), "attrs": dict(dataset.attrs), "n_total": done.size}


def learn(
    dataset_path: str | os.PathLike,
    out_path: str | os.PathLike,
    *,
    n_features: int | None = DEFAULT_N_FEATURES,
    C: float = DEFAULT_C,
    threshold: float | None = None,
    search: bool = False,
    cv: int = 5,
    solver: str = DEFAULT_SOLVER,
    n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
    n_neighbors: int = DEFAULT_N_NEIGHBORS,
    random_state: int | None = 0,
    overwrite: bool = False,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Learn the seven behaviours' models from a dataset and write the model file.

    Parameters
    ----------
    dataset_path : path
        An exploration dataset (zarr).
    out_path : path
        The model file to write (``.npz``; see :mod:`afford.learning.modelfile`).
    n_features, C, threshold
        Settings used for every behaviour unless ``search``.
    search : bool
        Choose ``n`` in :data:`FEATURE_GRID` and ``C`` in :data:`C_GRID` per behaviour by
        ``cv``-fold cross-validation (ReliefF once per fold; ~30 SVM fits per fold).
    cv : int
        Folds for the reported cross-validated accuracy (and the search); 0 skips it.
    solver, n_iterations, n_neighbors, random_state
        See :class:`AffordanceModel`.
    overwrite : bool
        Replace an existing model file.
    progress : callable, optional
        Called with a short message at each stage.

    Returns
    -------
    dict
        ``model``, ``dataset_id``, ``n_samples``, ``search``, ``cv``, per behaviour ``name``,
        ``n_features``, ``C``, ``n_selected``, ``success_rate`` and the cross-validated
        ``accuracy``, ``balanced_accuracy``, ``baseline``; their ``mean``; ``seconds``.
        With ``search`` the cross-validated scores are those of the chosen setting on the folds
        that chose it: optimistic by the choice among 30; judge on a fresh run with
        :func:`evaluate`.
    """
    started = time.perf_counter()
    say = progress or (lambda message: None)
    n_iterations = _iterations(n_iterations)
    check_writable(out_path, overwrite=overwrite, field="--out")
    if isinstance(cv, bool) or not isinstance(cv, int) or cv < 0 or cv == 1:
        raise InputError("--cv", cv, "must be 0 (no cross-validation) or at least 2")
    if search and cv < 2:
        raise InputError("--cv", cv, "--search needs cross-validation: at least 2 folds")
    data = load_training_data(dataset_path)
    X, Y, attrs = data["X"], data["Y"], data["attrs"]
    if X.shape[0] < MIN_EPISODES:
        raise InputError(
            "dataset", str(dataset_path), f"has {X.shape[0]} done episodes; need {MIN_EPISODES}"
        )
    settings = {
        "solver": solver,
        "n_iterations": n_iterations,
        "n_neighbors": n_neighbors,
        "random_state": random_state,
    }
    constant = [np.unique(Y[:, b]).size < 2 for b in range(N_BEHAVIOURS)]
    n_list: list[int | None] = [n_features] * N_BEHAVIOURS
    C_list: list[float] = [C] * N_BEHAVIOURS
    cv_rows: list[dict | None] = [None] * N_BEHAVIOURS
    searches: list[dict | None] = [None] * N_BEHAVIOURS
    if search:
        for b in range(N_BEHAVIOURS):
            if constant[b] or np.bincount(Y[:, b], minlength=2).min() < 2:
                continue
            say(f"searching n and C for behaviour {b}")
            found = search_behaviour(X, Y[:, b], cv=cv, **settings)
            n_list[b], C_list[b] = found["n_features"], found["C"]
            cv_rows[b] = found["cv"]
            searches[b] = found
    elif cv >= 2:
        say(f"{cv}-fold cross-validation")
        scores = cross_validate(
            X, Y, n_features=n_features, C=C, threshold=threshold, cv=cv, **settings
        )
        cv_rows = [None if row["accuracy"] is None else row for row in scores["behaviours"]]
    say("fitting the seven models on all episodes")
    model = AffordanceModel(n_features=n_list, C=C_list, threshold=threshold, **settings).fit(
        X,
        Y,
        feature_config=attrs.get("feature_config"),
        robot=attrs.get("robot"),
        scanner=attrs.get("scanner"),
        dataset_id=attrs.get("dataset_id"),
        cv_scores=[_plain_cv(r) for r in cv_rows],
        search=[None if s is None else {"grid": s["grid"]} for s in searches],
        behaviour_names=attrs.get("behaviour_names"),
    )
    save_model(model, out_path, overwrite=overwrite)
    names = model.metadata_["behaviour_names"]
    rows = []
    for b in range(N_BEHAVIOURS):
        cv_row = cv_rows[b] or {}
        rows.append(
            {
                "behaviour": b,
                "name": names[b],
                "n_features": n_list[b],
                "C": C_list[b],
                "n_selected": int(model.behaviours_[b].selected.size),
                "constant": constant[b],
                "success_rate": float(Y[:, b].mean()),
                "accuracy": cv_row.get("accuracy"),
                "balanced_accuracy": cv_row.get("balanced_accuracy"),
                "baseline": cv_row.get("baseline"),
            }
        )
    return {
        "model": str(out_path),
        "dataset": str(dataset_path),
        "dataset_id": attrs.get("dataset_id"),
        "n_samples": int(X.shape[0]),
        "search": bool(search),
        "cv": cv,
        "behaviours": rows,
        "mean": summarise(rows),
        "seconds": round(time.perf_counter() - started, 3),
    }


def _iterations(value: int | str | None) -> int | str | None:
    """ReliefF's m from the command line: an integer, or "all"."""
    if isinstance(value, str) and value != "all":
        try:
            value = int(value)
        except ValueError:
            raise InputError("--iterations", value, "must be a positive integer or 'all'") from None
    if isinstance(value, int) and (isinstance(value, bool) or value < 1):
        raise InputError("--iterations", value, "must be a positive integer or 'all'")
    return value


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def render_learn(result: dict[str, Any]) -> str:
    """``afford learn``'s result as a table for people."""
    head = "search" if result["search"] else "fixed n and C"
    lines = [
        f"{result['model']}: {result['n_samples']} episodes of {result['dataset_id']}, {head}, "
        f"{result['cv']}-fold cross-validated accuracy",
        f"{'behaviour':<16}{'n':>5}{'C':>7}{'success':>9}{'accuracy':>10}{'balanced':>10}"
        f"{'baseline':>10}",
    ]
    for row in result["behaviours"]:
        lines.append(
            f"{row['name']:<16}{row['n_selected']:>5}{row['C']:>7g}{row['success_rate']:>9.3f}"
            f"{_fmt(row['accuracy']):>10}{_fmt(row['balanced_accuracy']):>10}"
            f"{_fmt(row['baseline']):>10}" + ("  (one outcome only)" if row["constant"] else "")
        )
    mean = result["mean"]
    lines.append(
        f"{'mean':<37}{_fmt(mean['accuracy']):>10}{_fmt(mean['balanced_accuracy']):>10}"
        f"{_fmt(mean['baseline']):>10}"
    )
    lines.append(f"{result['seconds']:.1f} s")
    return "\n".join(lines)


def render_evaluate(result: dict[str, Any]) -> str:
    """``afford evaluate``'s result as a table for people."""
    lines = [f"{result['model']} on {result['n_samples']} episodes of {result['dataset_id']}"]
    if result["same_as_training"]:
        lines.append("warning: this is the training dataset; the figures are not held-out")
    lines.append(
        f"{'behaviour':<16}{'accuracy':>10}{'balanced':>10}{'baseline':>10}   confusion "
        "[[fail->fail, fail->ok], [ok->fail, ok->ok]]"
    )
    for row in result["behaviours"]:
        lines.append(
            f"{row['name']:<16}{row['accuracy']:>10.3f}{row['balanced_accuracy']:>10.3f}"
            f"{row['baseline']:>10.3f}   {row['confusion']}"
        )
    mean = result["mean"]
    lines.append(
        f"{'mean':<16}{_fmt(mean['accuracy']):>10}{_fmt(mean['balanced_accuracy']):>10}"
        f"{_fmt(mean['baseline']):>10}"
    )
    return "\n".join(lines)


def render_predict(result: dict[str, Any]) -> str:
    """``afford predict``'s result for people."""
    lines = [f"{result['image']} ({result['n_features_computed']} features computed)"]
    for row in result["behaviours"]:
        verdict = "afforded" if row["afforded"] else "not afforded"
        lines.append(f"{row['name']:<16}{verdict:>14}   margin {row['margin']:+.3f}")
    if result["png"]:
        lines.append(f"picture: {result['png']}")
    return "\n".join(lines)


def _plain_cv(row: dict | None) -> dict | None:
    if row is None:
        return None
    keys = (
        "n_splits",
        "accuracy",
        "accuracy_std",
        "balanced_accuracy",
        "baseline",
        "fold_accuracy",
        "fold_balanced_accuracy",
        "fold_baseline",
        "n_selected",
    )
    return {k: row[k] for k in keys if k in row}


def evaluate(model_path: str | os.PathLike, dataset_path: str | os.PathLike) -> dict[str, Any]:
    """Held-out accuracy, balanced accuracy and confusion per behaviour of a model on a dataset.

    Returns
    -------
    dict
        ``model``, ``dataset_id``, ``training_dataset_id``, ``same_as_training`` (True when the
        dataset is the one the model learned from: the figures are then not held-out),
        ``n_samples``, ``behaviours`` (see :func:`afford.learning.evaluate_predictions`), ``mean``.

    Raises
    ------
    InputError
        If the model or dataset is unreadable, or their features are not comparable (another
        feature config or feature count).
    """
    model = load_model(model_path)
    data = load_training_data(dataset_path)
    X, Y, attrs = data["X"], data["Y"], data["attrs"]
    if X.shape[0] == 0:
        raise InputError("dataset", str(dataset_path), "has no done episodes")
    if X.shape[1] != model.n_features_in_:
        raise InputError(
            "dataset",
            str(dataset_path),
            f"has {X.shape[1]} features per episode; the model expects {model.n_features_in_}",
        )
    trained_config = model.metadata_.get("feature_config")
    config = attrs.get("feature_config")
    if trained_config is not None and config is not None and _norm(trained_config) != _norm(config):
        raise InputError("dataset", str(dataset_path), "was made with another feature config")
    result = evaluate_model(model, X, Y)
    training_id = (model.metadata_.get("training") or {}).get("dataset_id")
    return {
        "model": str(model_path),
        "dataset": str(dataset_path),
        "dataset_id": attrs.get("dataset_id"),
        "training_dataset_id": training_id,
        "same_as_training": training_id is not None and training_id == attrs.get("dataset_id"),
        "n_samples": int(X.shape[0]),
        **result,
    }


def _norm(value: Any) -> Any:
    """Tuples as lists, so a dict from JSON compares equal to one from a dataclass."""
    if isinstance(value, dict):
        return {k: _norm(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_norm(v) for v in value]
    return value


def predict(
    model_path: str | os.PathLike,
    range_path: str | os.PathLike,
    *,
    png: str | os.PathLike | None = None,
    overwrite: bool = False,
) -> dict[str, Any]:
    """Afforded or not, and the margin, per behaviour, for one range image (a ``.npy`` file).

    Only the features the model uses are computed (perceptual economy, paper 5.3).

    Parameters
    ----------
    model_path : path
        A model file.
    range_path : path
        A ``.npy`` range image in metres, the processed size (360 x 360 by default).
    png : path, optional
        Also draw the range image with the seven behaviour directions marked (green afforded,
        red not).
    overwrite : bool
        Replace an existing ``png``.

    Returns
    -------
    dict
        ``model``, ``image``, ``behaviours`` (``name``, ``rotation_deg``, ``afforded``,
        ``margin``), ``n_features_computed``, ``png``.
    """
    if png is not None:
        check_writable(png, overwrite=overwrite, field="--png")
    model = load_model(model_path)
    image = _load_range(range_path)
    predicted, margins = model.predict_image(image, return_margins=True)
    names = model.metadata_.get("behaviour_names") or behaviour_names()
    rows = [
        {
            "behaviour": b,
            "name": names[b],
            "rotation_deg": BEHAVIOUR_ANGLES_DEG[b],
            "afforded": bool(predicted[b]),
            "margin": float(margins[b]),
        }
        for b in range(N_BEHAVIOURS)
    ]
    result = {
        "model": str(model_path),
        "image": str(range_path),
        "behaviours": rows,
        "n_features_computed": int(model.union_features_.size),
        "png": None,
    }
    if png is not None:
        _draw_prediction(png, image, rows, model)
        result["png"] = str(png)
    return result


def _load_range(path: str | os.PathLike) -> np.ndarray:
    path = Path(path)
    if not path.is_file():
        raise InputError("RANGE", str(path), "no such file")
    try:
        image = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as error:
        raise InputError("RANGE", str(path), f"not a readable .npy array ({error})") from None
    if not isinstance(image, np.ndarray) or image.ndim != 2:
        raise InputError("RANGE", str(path), "must hold one 2-D range image")
    return image


def _draw_prediction(png: Any, image: np.ndarray, rows: list[dict], model: AffordanceModel) -> None:
    """The range image with each behaviour's heading drawn as a vertical line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from afford._files import atomic_savefig
    from afford.config import from_dict
    from afford.geometry import ScannerSpec, angles_deg

    scanner_dict = model.metadata_.get("scanner")
    spec = ScannerSpec() if scanner_dict is None else from_dict(ScannerSpec, scanner_dict)
    alpha, _ = angles_deg(spec)
    n_cols = image.shape[1]
    if alpha.size != n_cols:
        alpha = spec.alpha_span_deg - (np.arange(n_cols) + 0.5) * (spec.alpha_span_deg / n_cols)
    figure, axis = plt.subplots(figsize=(6, 6))
    shown = axis.imshow(image, cmap="viridis")
    figure.colorbar(shown, ax=axis, label="range (m)", fraction=0.046)
    for row in rows:
        # Heading psi (left positive) is the scan-plane angle alpha = 90 + psi; columns run from
        # alpha near 180 (left) to near 0 (right), so interpolate on the reversed axis.
        column = float(np.interp(90.0 + row["rotation_deg"], alpha[::-1], np.arange(n_cols)[::-1]))
        colour = "limegreen" if row["afforded"] else "red"
        axis.axvline(column, color=colour, linewidth=2)
        axis.text(
            column,
            image.shape[0] + 4,
            f"{row['rotation_deg']:+.0f}",
            color=colour,
            ha="center",
            va="top",
            fontsize=8,
        )
    axis.set_title(
        "afforded (green) / not (red), per behaviour heading (deg, left positive)", fontsize=10
    )
    axis.set_xticks([])
    axis.set_yticks([])
    atomic_savefig(png, figure, dpi=100, bbox_inches="tight")
    plt.close(figure)
