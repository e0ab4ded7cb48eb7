"""An experiment's settings at one scale: a frozen dataclass, validated on construction.

Each experiment module declares its config class (the sizes of its datasets, sweeps and searches;
SI units in the names where the keys carry them) and ``SIZES``, one instance per scale
(``{"quick": ..., "paper": ...}``). The runner records :meth:`ExperimentConfig.sizes` as the
run's ``sizes`` in ``results.json`` and hands the same dict to ``run`` as ``ctx.sizes``. A field
is never renamed: committed ``results.json`` files store these keys, their renders read them,
and memoised work in the cache is keyed by their values.

A bad value (a config built by hand) is one :class:`~afford.errors.InputError` naming the
field, as for every config of afford (:mod:`afford.validation`)::

    ClutterConfig(episodes=0, n_relevant=160, C=250.0, cv=5)
    # InputError: episodes: must be > 0 (got 0)
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Strict

from afford.errors import InputError
from afford.validation import Field, PositiveFloat, PositiveInt, frozen, to_dict

__all__ = [
    "Counts",
    "Degrees",
    "ExperimentConfig",
    "Folds",
    "LearnedConfig",
    "Orientations",
    "PositiveFloats",
    "SlopeDeg",
    "check_below",
    "check_two_rounds",
]

#: Cross-validation folds: at least two (one fold leaves nothing to test on).
Folds = Annotated[int, Strict(), Field(ge=2)]
#: A slope in degrees, in (0, 89]: a ramp steeper than that is a wall.
SlopeDeg = Annotated[float, Strict(), Field(gt=0, le=89, allow_inf_nan=False)]
#: A direction in degrees, in [-90, 90] (an orientation of a ramp or a gap to the robot).
Degrees = Annotated[float, Strict(), Field(ge=-90, le=90, allow_inf_nan=False)]
#: At least one orientation.
Orientations = Annotated[tuple[Degrees, ...], Field(min_length=1)]
#: At least one positive count (feature counts of a grid, subset sizes).
Counts = Annotated[tuple[PositiveInt, ...], Field(min_length=1)]
#: At least one positive number (a grid of C).
PositiveFloats = Annotated[tuple[PositiveFloat, ...], Field(min_length=1)]


@frozen
class ExperimentConfig:
    """The base of every experiment's config: no fields of its own, its :meth:`sizes`."""

    def sizes(self) -> dict[str, Any]:
        """The fields in declared order as JSON data (tuples as lists): the run's ``sizes``."""
        return to_dict(self)


@frozen
class LearnedConfig(ExperimentConfig):
    """A dataset explored and the model learned from it, cross-validated.

    Attributes
    ----------
    episodes : int
        Episodes of the dataset.
    n_relevant : int
        Features the model keeps (ReliefF's top).
    C : float
        The linear SVM's regularisation.
    cv : int
        Cross-validation folds.
    """

    episodes: PositiveInt
    n_relevant: PositiveInt
    C: PositiveFloat
    cv: Folds


def check_below(config: Any, step: str, top: str) -> None:
    """InputError on ``step`` unless it is at most ``top`` (a sweep's step and its end)."""
    if getattr(config, step) > getattr(config, top):
        raise InputError(step, getattr(config, step), f"must be <= {top} ({getattr(config, top)})")


def check_two_rounds(config: Any, round_size: str, episodes: str) -> None:
    """InputError on ``round_size`` unless an active run of ``episodes`` holds two such rounds
    (its first, random round and at least one chosen by a model)."""
    size, total = getattr(config, round_size), getattr(config, episodes)
    if 2 * size > total:
        raise InputError(round_size, size, f"must leave two rounds in {episodes} {total}")
