"""What every kind of traversability model predicts with: per-behaviour margins, from arrays.

:class:`BehaviourPredictor` is the prediction half shared by the model kinds
(:class:`afford.learning.AffordanceModel`, the paper's ReliefF + linear SVM, and
:class:`afford.learning.BoostedAffordanceModel`, gradient-boosted trees): given fitted
``behaviours_`` (one object per behaviour with ``selected``, the ascending feature indices it
reads, ``constant`` and ``margins(X)``, (n,) float64 with positive = afforded), it provides
``decision_function``, ``predict``, ``score``, ``predict_image`` (only the features some
behaviour reads are computed), ``known_behaviours`` and ``perception_configs``, which is all
``afford predict``, ``evaluate`` and ``navigate`` call on a model.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.metrics import accuracy_score
from sklearn.utils.validation import check_is_fitted, validate_data

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, BEHAVIOUR_NAMES
from afford.errors import InputError
from afford.learning.pipeline import predict_labels

__all__ = [
    "BehaviourPredictor",
    "data_error",
    "default_behaviour_names",
    "default_rotations_deg",
    "shared_classes",
]


def default_behaviour_names(k: int) -> list[str]:
    """Names of ``k`` behaviours: the seven of the paper (``"turn-60"``...), else ``"b0"``..."""
    return list(BEHAVIOUR_NAMES) if k == len(BEHAVIOUR_NAMES) else [f"b{b}" for b in range(k)]


def default_rotations_deg(k: int) -> list[float | None]:
    """The in-place rotation of each of ``k`` behaviours (the paper's seven), else None."""
    return list(BEHAVIOUR_ANGLES_DEG) if k == len(BEHAVIOUR_ANGLES_DEG) else [None] * k


def data_error(error: ValueError, field: str, value: Any) -> InputError:
    """scikit-learn's ``ValueError`` about input data as one :class:`InputError` line.

    InputError is a ValueError, and the first line of scikit-learn's message stays in it.
    """
    if isinstance(error, InputError):
        return error
    lines = str(error).strip().splitlines()
    # The first line says what is wrong; a last line saying how to fix it stays too.
    reason = lines[0] if len(lines) == 1 else f"{lines[0]} {lines[-1]}"
    return InputError(field, value, reason)


def shared_classes(classes: Sequence[np.ndarray], *, single_output: bool) -> Any:
    """``classes_`` of k behaviours: one array when they all have the same (outcomes 0/1:
    ``[0, 1]``, as scikit-learn's multi-label classifiers report), else a list of k arrays."""
    first = classes[0]
    if single_output or all(
        c.dtype == first.dtype and np.array_equal(c, first) for c in classes[1:]
    ):
        return first
    return list(classes)


class BehaviourPredictor:
    """Prediction from fitted per-behaviour models (a mixin of the model kinds).

    The class using it sets, when fitted: ``behaviours_`` (list of k objects with
    ``selected`` ((n_b,) int64, ascending), ``constant`` (bool) and ``margins(X)`` ((n, F)
    -> (n,) float64, positive: ``classes_[1]``, afforded)), ``classes_``, ``single_output_``,
    ``n_features_in_``, and the parameters ``feature_config`` and ``scanner``.
    """

    # -- what the model uses --------------------------------------------------------------------

    @property
    def classes_per_behaviour_(self) -> list[np.ndarray]:
        """``classes_`` as a list of k arrays, however ``classes_`` is shared."""
        check_is_fitted(self, "behaviours_")
        if isinstance(self.classes_, list):
            return list(self.classes_)
        return [self.classes_] * len(self.behaviours_)

    @property
    def selected_features_(self) -> list[np.ndarray]:
        """Indices of the features each behaviour uses."""
        check_is_fitted(self, "behaviours_")
        return [b.selected for b in self.behaviours_]

    @property
    def union_features_(self) -> np.ndarray:
        """(n,) int64: the features any behaviour uses, ascending (what an image must yield)."""
        check_is_fitted(self, "behaviours_")
        return np.unique(np.concatenate([b.selected for b in self.behaviours_])).astype(np.int64)

    # -- prediction -----------------------------------------------------------------------------

    def _features(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self, "behaviours_")
        try:
            return validate_data(self, X, reset=False, dtype=[np.float64, np.float32])
        except ValueError as error:
            raise data_error(error, "features", np.shape(X)) from None

    def decision_function(self, X: np.ndarray) -> np.ndarray:
        """Margins per behaviour (the SVM's margins; the trees' log-odds).

        Parameters
        ----------
        X : (n, F) float
            Feature vectors (F = ``n_features_in_``).

        Returns
        -------
        (n, k) float64, or (n,) when fitted on a 1-D ``Y``
            Positive: the behaviour's positive class (success: traversable).
        """
        X = self._features(X)
        margins = np.empty((X.shape[0], len(self.behaviours_)), np.float64)
        for b, behaviour in enumerate(self.behaviours_):
            margins[:, b] = behaviour.margins(X)
        return margins[:, 0] if self.single_output_ else margins

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Outcome per behaviour: ``classes_[1]`` (1, success) where the margin is positive.

        Returns
        -------
        (n, k) labels, or (n,) when fitted on a 1-D ``Y``
        """
        margins = self.decision_function(X)
        if self.single_output_:
            return predict_labels(self.classes_, margins)
        return np.column_stack(
            [predict_labels(c, margins[:, b]) for b, c in enumerate(self.classes_per_behaviour_)]
        )

    def score(self, X: np.ndarray, y: np.ndarray, sample_weight: Any = None) -> float:
        """Mean over behaviours of the accuracy (the paper's mean accuracy); one: its accuracy."""
        predicted = self.predict(X)
        y = np.asarray(y)
        if predicted.ndim == 1:
            return float(
                accuracy_score(y.reshape(predicted.shape), predicted, sample_weight=sample_weight)
            )
        y = y.reshape(predicted.shape)
        return float(
            np.mean(
                [
                    accuracy_score(y[:, b], predicted[:, b], sample_weight=sample_weight)
                    for b in range(predicted.shape[1])
                ]
            )
        )

    def predict_image(
        self,
        range_image: np.ndarray,
        *,
        coverage: np.ndarray | None = None,
        return_margins: bool = False,
    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Afforded or not from a range image, computing only the features the model uses.

        Calls ``afford.perception.extract_features(image, feature_config=..., scanner=...,
        select=union_features_)`` with :attr:`feature_config` and :attr:`scanner` (paper 5.3).

        Parameters
        ----------
        range_image : (H, W) float
            A down-scaled range image in metres (360 x 360 by default).
        coverage : (H, W) bool, optional
            The pixels the sensor saw (:mod:`afford.sensors.clouds`). A behaviour is then
            *unknown* where any of its selected features reads a pixel outside it
            (:meth:`known_behaviours`): a feature computed over pixels nobody looked at would be
            a guess presented as an answer.
        return_margins : bool
            Also return the margins.

        Returns
        -------
        (k,) bool, and (k,) float64 margins if asked
            True where the margin is positive (``classes_[1]``, success); equal to
            ``decision_function(full_features) > 0`` for the same image, exactly. With
            ``coverage``: ``numpy.ma.MaskedArray`` s, masked where unknown
            (``.tolist()`` gives ``True`` / ``False`` / ``None``); the unmasked values are the
            ones computed without ``coverage``.
        """
        from afford.perception import extract_features

        check_is_fitted(self, "behaviours_")
        config, scanner = self.perception_configs()
        known = None if coverage is None else self.known_behaviours(coverage)
        union = self.union_features_
        values = np.asarray(
            extract_features(range_image, feature_config=config, scanner=scanner, select=union)
        )
        if values.shape != union.shape:
            raise RuntimeError(f"extract_features returned {values.shape}, not {union.shape}")
        # A full-length row, so that prediction runs exactly the code of decision_function().
        full = np.zeros((1, self.n_features_in_), dtype=values.dtype)
        full[0, union] = values
        margins = np.array([b.margins(full)[0] for b in self.behaviours_])
        predicted = margins > 0.0
        if known is not None:
            predicted = np.ma.MaskedArray(predicted, mask=~known)
            margins = np.ma.MaskedArray(margins, mask=~known)
        return (predicted, margins) if return_margins else predicted

    def known_behaviours(self, coverage: np.ndarray) -> np.ndarray:
        """Which behaviours a range image with this coverage answers.

        A behaviour is known when every pixel its selected features read is covered: a
        distance statistic reads its cell's pixels; a histogram bin reads the cell's pixels
        that can have a normal (row and column ``>= neighbour_px``) and their two neighbours,
        ``neighbour_px`` up and ``neighbour_px`` left (:mod:`afford.perception.features`).

        Parameters
        ----------
        coverage : (H, W) bool
            ``feature_config.image_shape``.

        Returns
        -------
        (k,) bool
        """
        from afford.perception import FeatureConfig

        check_is_fitted(self, "behaviours_")
        config, _ = self.perception_configs()
        config = config or FeatureConfig()
        coverage = np.asarray(coverage)
        if coverage.dtype != bool or coverage.shape != tuple(config.image_shape):
            raise InputError(
                "coverage",
                f"{coverage.dtype} {coverage.shape}",
                f"must be a bool mask of the image's shape {tuple(config.image_shape)}",
            )
        if coverage.all():
            return np.ones(len(self.behaviours_), dtype=bool)
        from afford.perception import feature_blindness

        union = self.union_features_
        blind = feature_blindness(~coverage, config, union)
        return np.array(
            [not blind[np.searchsorted(union, b.selected)].any() for b in self.behaviours_],
            dtype=bool,
        )

    def perception_configs(self) -> tuple[Any, Any]:
        """:attr:`feature_config` and :attr:`scanner` as perception's dataclasses (or None)."""
        from afford.perception import FeatureConfig
        from afford.sensors import sensor_from_dict
        from afford.validation import from_dict

        config, scanner = self.feature_config, self.scanner
        if isinstance(config, dict):
            config = from_dict(FeatureConfig, config, where="model.feature_config")
        if isinstance(scanner, dict):
            scanner = sensor_from_dict(scanner, where="model.scanner")
        return config, scanner
