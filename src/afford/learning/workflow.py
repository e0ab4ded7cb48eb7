"""What ``afford learn``, ``afford evaluate`` and ``afford predict`` compute, on arrays.

Each takes data (features and outcomes, a fitted model, a range image), does one job and
returns plain data; reading and writing files, and rendering text, is the command layer's
(:mod:`afford.commands.learning`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.jsondata import json_ready
from afford.learning.boosting import BoostedAffordanceModel
from afford.learning.config import BoostingConfig, LearningConfig, SearchConfig
from afford.learning.evaluation import (
    cross_validate,
    cross_validate_boosted,
    evaluate_model,
    outcome_matrix,
    summarise,
)
from afford.learning.model import AffordanceModel, default_behaviour_names, default_rotations_deg

__all__ = ["LearnResult", "learn", "learner_of", "evaluate", "predict", "CV_KEYS"]

#: The cross-validation scores a model file records per behaviour.
CV_KEYS = (
    "n_splits",
    "accuracy",
    "accuracy_std",
    "balanced_accuracy",
    "baseline",
    "fold_accuracy",
    "fold_balanced_accuracy",
    "fold_baseline",
    "n_selected",
    "n_trees",
)


def learner_of(config: LearningConfig | BoostingConfig) -> dict[str, Any]:
    """The resolved learner: its ``kind`` (``"svm"``, ``"hgb"``) and its whole ``config``."""
    from afford.validation import to_dict

    return {
        "kind": "hgb" if isinstance(config, BoostingConfig) else "svm",
        "config": to_dict(config),
    }


@dataclasses.dataclass(frozen=True)
class LearnResult:
    """A fitted model, where it came from, and its cross-validated scores.

    Attributes
    ----------
    model : AffordanceModel or BoostedAffordanceModel
    provenance : dict (JSON-serialisable)
        ``behaviour_names``, ``rotation_deg``, ``robot``, ``training`` (``dataset_id``,
        ``n_samples``, ``class_counts``), ``cv`` and ``search`` per behaviour: what the model
        file records beside the model (:func:`afford.io.models.save_model`); ``learner``:
        :func:`learner_of` the config (the file records it as ``kind`` and ``learning``).
    behaviours : list of dict
        Per behaviour ``behaviour``, ``name``, ``n_features`` (ReliefF's n used; for ``hgb``
        its ``n_relevant``, None on every feature), ``C`` (None for ``hgb``), ``n_trees``
        (``hgb`` only),
        ``n_selected`` (features used: selected, or split on), ``constant``, ``success_rate``
        and the cross-validated ``accuracy``, ``balanced_accuracy``, ``baseline`` (None without
        cross-validation).
    mean : dict
        Means of the three scores over the scored behaviours.
    """

    model: AffordanceModel | BoostedAffordanceModel
    provenance: dict[str, Any]
    behaviours: list[dict[str, Any]]
    mean: dict[str, float | None]


def learn(
    X: np.ndarray,
    Y: np.ndarray,
    *,
    config: LearningConfig | BoostingConfig | None = None,
    search: bool = False,
    cv: int = 5,
    names: Sequence[str] | None = None,
    feature_config: dict | None = None,
    scanner: dict | None = None,
    robot: dict | None = None,
    dataset_id: str | None = None,
    progress: Callable[[str], None] | None = None,
    n_threads: int | None = None,
    n_jobs: int | None = None,
) -> LearnResult:
    """Learn every behaviour's model, with cross-validated scores.

    Parameters
    ----------
    X : (N, F) float
        Features of the done episodes.
    Y : (N, k) 0/1
        Their outcomes (1 = success).
    config : LearningConfig or BoostingConfig, optional
        The settings of every behaviour, and the model kind: a :class:`LearningConfig` (the
        paper's by default) fits :class:`AffordanceModel` (``svm``), a
        :class:`BoostingConfig` :class:`BoostedAffordanceModel` (``hgb``). With ``search``
        (``svm`` only), all but ``n_relevant`` and ``C``, which each behaviour chooses.
    search : bool
        Choose ``n`` and ``C`` per behaviour in the Appendix's grid by ``cv``-fold
        cross-validation (ReliefF once per fold). The reported scores are those of the chosen
        setting on the folds that chose it: optimistic by the choice among 30.
    cv : int
        Folds of the reported cross-validated scores (and of the search); 0: none.
    names : sequence of k str, optional
        The behaviours' names (the dataset's).
    feature_config, scanner : dict, optional
        The perception settings and scanner of the features: the model's (for images).
    robot, dataset_id : optional
        Recorded in the provenance.
    progress : callable, optional
        Called with a short message at each stage.
    n_threads : int or None
        OpenMP threads of the ``hgb`` kind's fits (None: OpenMP's default).
    n_jobs : int or None
        Processes of the ``hgb`` kind's fits, cross-validation's folds included
        (:func:`afford.learning.jobs.run_jobs`; None: this one). The model does not depend on
        it.

    Returns
    -------
    LearnResult
    """
    say = progress or (lambda message: None)
    config = config or LearningConfig()
    boosted = isinstance(config, BoostingConfig)
    if isinstance(cv, bool) or not isinstance(cv, int) or cv < 0 or cv == 1:
        raise InputError("--cv", cv, "must be 0 (no cross-validation) or at least 2")
    if search and boosted:
        raise InputError(
            "--search", "--learner hgb", "searches the SVM's n and C: only with --learner svm"
        )
    if search and cv < 2:
        raise InputError("--cv", cv, "--search needs cross-validation: at least 2 folds")
    X = np.asarray(X)
    Y = outcome_matrix(Y, X.shape[0])
    k = Y.shape[1]
    names = list(names) if names is not None else default_behaviour_names(k)
    if len(names) != k:
        raise InputError("behaviour_names", names, f"must name {k} behaviours")
    if boosted:
        model: AffordanceModel | BoostedAffordanceModel = BoostedAffordanceModel(
            config=config,
            feature_config=feature_config,
            scanner=scanner,
            n_threads=n_threads,
            n_jobs=n_jobs,
        )
    else:
        model = AffordanceModel(
            config=config,
            search=SearchConfig(cv=cv) if search else None,
            feature_config=feature_config,
            scanner=scanner,
        )
    cv_rows: list[dict | None] = [None] * k
    if search:
        say(f"searching n and C for each of the {k} behaviours, then fitting them")
        model.fit(X, Y)
        cv_rows = [None if s is None else s["cv"] for s in model.searches_]
    else:
        if cv >= 2:
            say(f"{cv}-fold cross-validation")
            if boosted:
                scores = cross_validate_boosted(
                    X, Y, config=config, cv=cv, names=names, n_threads=n_threads, n_jobs=n_jobs
                )
            else:
                scores = cross_validate(X, Y, config=config, cv=cv, names=names)
            cv_rows = [None if row["accuracy"] is None else row for row in scores["behaviours"]]
        say(f"fitting the {k} models on all episodes")
        model.fit(X, Y)
    provenance = {
        "behaviour_names": names,
        "rotation_deg": default_rotations_deg(k),
        "robot": robot,
        "training": {
            "dataset_id": dataset_id,
            "n_samples": int(X.shape[0]),
            "class_counts": model.class_counts_.tolist(),  # per behaviour: [fails, successes]
        },
        "cv": [
            None if r is None else {key: r[key] for key in CV_KEYS if key in r} for r in cv_rows
        ],
        "search": [None if s is None else {"grid": s["grid"]} for s in model.searches_],
        "learner": learner_of(config),
    }
    rows = []
    for b in range(k):
        cv_row = cv_rows[b] or {}
        used = model.behaviour_configs_[b]
        rows.append(
            {
                "behaviour": b,
                "name": names[b],
                "n_features": used.n_relevant,
                "C": None if boosted else used.C,
                **({"n_trees": model.behaviours_[b].n_trees} if boosted else {}),
                "n_selected": int(model.behaviours_[b].selected.size),
                "constant": bool(model.behaviours_[b].constant),
                "success_rate": float(Y[:, b].mean()),
                "accuracy": cv_row.get("accuracy"),
                "balanced_accuracy": cv_row.get("balanced_accuracy"),
                "baseline": cv_row.get("baseline"),
            }
        )
    return LearnResult(model=model, provenance=provenance, behaviours=rows, mean=summarise(rows))


def evaluate(
    model: AffordanceModel,
    X: np.ndarray,
    Y: np.ndarray,
    *,
    feature_config: dict | None = None,
    names: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Held-out accuracy, balanced accuracy and confusion per behaviour of a model on data.

    Parameters
    ----------
    model : AffordanceModel
    X : (n, F) float
    Y : (n, k) 0/1
    feature_config : dict, optional
        The data's feature config: refused when the model's is another.
    names : sequence of k str, optional

    Returns
    -------
    dict
        ``n_samples``, ``behaviours`` (see :func:`afford.learning.evaluate_predictions`),
        ``mean``.

    Raises
    ------
    InputError
        No samples, or features not comparable with the model's (another feature count or
        feature config).
    """
    X = np.asarray(X)
    if X.shape[0] == 0:
        raise InputError("dataset", X.shape, "has no done episodes")
    if X.ndim != 2 or X.shape[1] != model.n_features_in_:
        raise InputError(
            "dataset",
            X.shape,
            f"has {X.shape[-1]} features per episode; the model expects {model.n_features_in_}",
        )
    trained = model.feature_config
    if trained is not None and not isinstance(trained, dict):
        trained = dataclasses.asdict(trained)
    if trained is not None and feature_config is not None:
        if json_ready(trained) != json_ready(feature_config):
            raise InputError("dataset", "feature_config", "was made with another feature config")
    return {"n_samples": int(X.shape[0]), **evaluate_model(model, X, Y, names=names)}


def predict(
    model: AffordanceModel,
    image: np.ndarray,
    *,
    names: Sequence[str] | None = None,
    rotations_deg: Sequence[float | None] | None = None,
    coverage: np.ndarray | None = None,
) -> dict[str, Any]:
    """Afforded or not, and the margin, per behaviour, for one down-scaled range image.

    Only the features the model uses are computed (perceptual economy, paper 5.3).

    Parameters
    ----------
    coverage : (H, W) bool, optional
        The pixels the sensor saw (a partial field of view): a behaviour whose selected
        features read a pixel it did not see is unknown (``afforded`` and ``margin`` None).

    Returns
    -------
    dict
        ``behaviours`` (``behaviour``, ``name``, ``rotation_deg``, ``afforded`` (True, False or
        None), ``margin`` (None where unknown)), ``n_features_computed``.
    """
    predicted, margins = model.predict_image(image, coverage=coverage, return_margins=True)
    unknown = np.ma.getmaskarray(predicted)
    k = np.size(margins)
    names = list(names) if names is not None else default_behaviour_names(k)
    rotations = list(rotations_deg) if rotations_deg is not None else default_rotations_deg(k)
    rows = [
        {
            "behaviour": b,
            "name": names[b],
            "rotation_deg": rotations[b],
            "afforded": None if unknown[b] else bool(predicted[b]),
            "margin": None if unknown[b] else float(margins[b]),
        }
        for b in range(k)
    ]
    return {"behaviours": rows, "n_features_computed": int(model.union_features_.size)}
