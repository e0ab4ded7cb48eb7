"""Active exploration's model of a round: one linear SVM per behaviour, and how unsure it is.

A round of active exploration (:mod:`afford.data.active`) scores its candidate scenes with the
model learned from every episode of the rounds before it. That model is the paper's (MinMax ->
ReliefF -> linear SVM per behaviour, :class:`afford.learning.pipeline.BehaviourClassifier`),
with one saving: ReliefF, which costs most of a fit, re-selects the features only every few
rounds (``reselect``); in between, each behaviour keeps its last selected features and only its
min-max scaling and SVM are refitted on all the episodes so far.

The uncertainty of a candidate with features ``x`` is

    u(x) = min over behaviours b with two outcomes so far of |m_b(x)| / s_b

where ``m_b`` is behaviour ``b``'s SVM margin and ``s_b`` the median of ``|m_b|`` over the
episodes the model was fitted on. Dividing by ``s_b`` puts every behaviour on its own scale
("nearer the boundary than the typical training episode" reads the same for a behaviour that
nearly always succeeds as for a balanced one), so that no behaviour's margins dominate the
minimum merely by the size of its weights. A behaviour with one outcome so far has no boundary
to be near: it is left out of the minimum. With no behaviour of two outcomes, ``u`` is ``inf``
for every candidate and a round takes its candidates in pool order: a random draw.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from afford.learning.config import LearningConfig, make_svm
from afford.learning.pipeline import BehaviourClassifier, BehaviourModel, binary_labels

__all__ = ["RoundModel", "fit_round_model", "refit_behaviour"]

#: The smallest margin scale: a behaviour whose training margins are all (nearly) 0 would
#: otherwise divide by 0.
MIN_MARGIN_SCALE = 1e-12


@dataclasses.dataclass(frozen=True, eq=False)
class RoundModel:
    """The model a round scores its candidates with.

    Attributes
    ----------
    behaviours : tuple of BehaviourModel or None
        Per behaviour its fitted linear model (``selected`` features, their min-max
        ``scale`` and ``offset``, SVM ``coef`` and ``intercept``), or None where its outcomes
        so far are of one class.
    margin_scale : ndarray, shape (n_behaviours,), float64
        ``s_b``: the median ``|margin|`` over the training episodes; NaN where None.
    reselected : ndarray, shape (n_behaviours,), bool
        Whether ReliefF chose the behaviour's features at this round (else they are kept from
        an earlier round's).
    trained_on : int
        Number of episodes the model was fitted on (the first ``trained_on`` of the dataset).
    """

    behaviours: tuple[BehaviourModel | None, ...]
    margin_scale: np.ndarray
    reselected: np.ndarray
    trained_on: int

    @property
    def scored(self) -> bool:
        """Whether any behaviour has a boundary (two outcomes so far) to score candidates by."""
        return any(model is not None for model in self.behaviours)

    def uncertainty(self, features: np.ndarray) -> np.ndarray:
        """``u`` of each candidate (module docstring): smaller is more uncertain.

        Parameters
        ----------
        features : ndarray, shape (n, n_features), float32
            The candidates' feature vectors.

        Returns
        -------
        ndarray, shape (n,), float64
            Non-negative; ``inf`` for every candidate when no behaviour has two outcomes.
        """
        features = np.asarray(features)
        scores = np.full(features.shape[0], np.inf)
        for model, scale in zip(self.behaviours, self.margin_scale, strict=True):
            if model is not None:
                scores = np.minimum(scores, np.abs(model.margins(features)) / scale)
        return scores


def refit_behaviour(
    X: np.ndarray, codes: np.ndarray, selected: np.ndarray, config: LearningConfig
) -> BehaviourModel:
    """Refit one behaviour's scaling and SVM on features it keeps (no ReliefF).

    The same arithmetic as :class:`BehaviourClassifier` with ``selected`` as ReliefF's choice:
    min-max scaling is per feature, so scaling the selected columns alone gives the pipeline's
    values, and the SVM is ``make_svm(config)`` on them.

    Parameters
    ----------
    X : ndarray, shape (N, F)
        Training features.
    codes : ndarray, shape (N,), int
        Outcomes as 0/1 codes (:func:`afford.learning.pipeline.binary_labels`), both present.
    selected : ndarray, shape (n,), int64
        The features to keep, ascending.
    config : LearningConfig
        ``C``, ``solver`` and ``false_afforded_cost`` of the SVM.
    """
    from sklearn.preprocessing import MinMaxScaler

    columns = np.asarray(X[:, selected], dtype=np.float64)
    scaler = MinMaxScaler().fit(columns)
    svm = make_svm(config).fit(scaler.transform(columns), codes)
    return BehaviourModel(
        selected=np.asarray(selected, dtype=np.int64),
        scale=scaler.scale_.astype(np.float64),
        offset=scaler.min_.astype(np.float64),
        coef=np.asarray(svm.coef_, dtype=np.float64).reshape(-1),
        intercept=float(np.asarray(svm.intercept_).reshape(-1)[0]),
        relevance=np.zeros(0, np.float64),
    )


def fit_round_model(
    X: np.ndarray,
    Y: np.ndarray,
    *,
    config: LearningConfig,
    reselect: bool,
    kept: Sequence[np.ndarray | None] | None = None,
) -> RoundModel:
    """The model of a round, from the features and outcomes of every episode before it.

    Parameters
    ----------
    X : ndarray, shape (N, F), float32
        Features of the episodes so far.
    Y : ndarray, shape (N, n_behaviours), int8
        Their outcomes (1 success, 0 fail).
    config : LearningConfig
        The scorer's settings (the paper's by default: 320 features, C = 250).
    reselect : bool
        Run ReliefF for every behaviour (a full fit, :class:`BehaviourClassifier`); otherwise
        only for a behaviour without ``kept`` features (one that had a single outcome at the
        last re-selection).
    kept : sequence of ndarray or None, optional
        Per behaviour the features an earlier round's ReliefF chose (None: none yet).

    Returns
    -------
    RoundModel
    """
    X = np.asarray(X)
    Y = np.asarray(Y)
    n_behaviours = Y.shape[1]
    kept = list(kept) if kept is not None else [None] * n_behaviours
    models: list[BehaviourModel | None] = []
    scales = np.full(n_behaviours, np.nan)
    reselected = np.zeros(n_behaviours, dtype=bool)
    for b in range(n_behaviours):
        _, codes = binary_labels(Y[:, b])
        if np.unique(codes).size < 2:
            models.append(None)
            continue
        if reselect or kept[b] is None:
            model = BehaviourClassifier(config).fit(X, Y[:, b]).model_
            reselected[b] = True
        else:
            model = refit_behaviour(X, codes, kept[b], config)
        models.append(model)
        scales[b] = max(float(np.median(np.abs(model.margins(X)))), MIN_MARGIN_SCALE)
    return RoundModel(
        behaviours=tuple(models),
        margin_scale=scales,
        reselected=reselected,
        trained_on=int(X.shape[0]),
    )
