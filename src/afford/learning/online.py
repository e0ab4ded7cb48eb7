"""Learning while driving: every executed behaviour's physics outcome updates its model.

Beyond the paper, whose robot learns once, offline, from its exploration. A robot that drives
on with its model keeps meeting the situations its training scenes never showed (a ball pushed
against a wall jams; a room's walls fill cells the training scans saw empty), and each motion it
executes is judged by the physics exactly as in exploration: that judgement labels the scan the
motion was chosen on, for that behaviour. :class:`OnlineLearner` takes such examples one at a
time and updates the behaviour's linear SVM (its weights on the selected, scaled features and
its bias) by the passive-aggressive rule PA-I (Crammer et al. 2006, "Online Passive-Aggressive
Algorithms", JMLR 7): with margin ``m`` of the example, label ``y = +1`` (succeeded) or ``-1``,
and its scaled features ``z`` (a constant 1 appended for the bias),

    loss = max(0, 1 - y m),  step = min(aggressiveness, loss / |z|^2),  w <- w + step y z.

An example the model already gets right with a margin of at least 1 changes nothing; a wrong one
moves the weights just enough (capped by ``aggressiveness``) to get it right. The features stay
the ones ReliefF selected offline, so the prediction stays as cheap as the model's. Only linear
models (the ``svm`` kind) can be updated this way.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Any

import numpy as np

from afford.errors import InputError

__all__ = ["DEFAULT_AGGRESSIVENESS", "OnlineLearner"]

#: PA-I's cap on one example's step. Small: one example is one scan among thousands the model
#: learned from, and its label may be the physics' noise (a drive that just fails its 85 %).
DEFAULT_AGGRESSIVENESS = 0.05


class OnlineLearner:
    """A copy of a linear affordance model, updated one labelled example at a time.

    Parameters
    ----------
    model : afford.learning.AffordanceModel
        A fitted model of the ``svm`` kind (left untouched: the learner updates a copy).
    aggressiveness : float
        PA-I's cap on one example's step (> 0).

    Attributes
    ----------
    model : AffordanceModel
        The updated copy: predict with it as with the original.
    examples, updates : int
        Examples seen, and those that changed the weights.
    """

    def __init__(self, model: Any, *, aggressiveness: float = DEFAULT_AGGRESSIVENESS) -> None:
        behaviours = getattr(model, "behaviours_", None)
        if behaviours is None or not all(hasattr(b, "coef") for b in behaviours):
            raise InputError(
                "--learn-online", type(model).__name__, "needs a model of the svm kind (linear)"
            )
        if (
            isinstance(aggressiveness, bool)
            or not isinstance(aggressiveness, int | float)
            or not math.isfinite(aggressiveness)
            or aggressiveness <= 0
        ):
            raise InputError("aggressiveness", aggressiveness, "must be a number > 0")
        self.model = copy.deepcopy(model)
        self.aggressiveness = float(aggressiveness)
        self.examples = 0
        self.updates = 0

    def learn(self, features: np.ndarray, behaviour: int, succeeded: bool) -> bool:
        """Take one example: the scan's features, the behaviour executed, what the physics said.

        Parameters
        ----------
        features : (F,) float
            The scan's features (all of them, as :func:`afford.perception.extract_features`).
        behaviour : int
            The behaviour's index.
        succeeded : bool
            The physics' outcome.

        Returns
        -------
        bool
            Whether the weights changed.
        """
        row = np.asarray(features, dtype=np.float64).reshape(1, -1)
        if row.shape[1] != self.model.n_features_in_:
            raise InputError("features", row.shape, f"must be {self.model.n_features_in_} values")
        self.examples += 1
        current = self.model.behaviours_[behaviour]
        if current.constant:
            return False
        sign = 1.0 if succeeded else -1.0
        # The positive class is success unless the behaviour never succeeded offline.
        if self.model.classes_[1] != 1:
            sign = -sign
        margin = float(current.margins(row)[0])
        loss = max(0.0, 1.0 - sign * margin)
        if loss == 0.0:
            return False
        scaled = row[0, current.selected] * current.scale + current.offset
        step = min(self.aggressiveness, loss / (float(scaled @ scaled) + 1.0))
        self.model.behaviours_[behaviour] = dataclasses.replace(
            current,
            coef=current.coef + step * sign * scaled,
            intercept=float(current.intercept + step * sign),
        )
        self.updates += 1
        return True
