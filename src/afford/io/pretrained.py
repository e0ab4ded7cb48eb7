"""Models that ship with afford, by name: ``general-hgb``, the recommended recipe's model, and
``general``, the same scenes with the paper's learner, for furniture and single things; ``rooms``
and ``rooms-svm``, the models for office rooms.

Wherever a model file is expected (``afford predict MODEL``, ``afford evaluate MODEL``,
``afford navigate --model``, :func:`afford.io.models.read_model`), a name of
:data:`PACKAGED_MODELS` with no file of that name reads the packaged model instead.

``general`` is learned from 5000 episodes of the ``simple`` sampler (clutter's objects with
fixed posts, bars, slabs and blocks; no furniture), seed 0, with the paper's learner and
settings (ReliefF top 320, linear SVM C = 250), by

.. code-block:: bash

    afford explore --sampler simple --episodes 5000 --seed 0 --out simple.zarr
    afford learn simple.zarr --out general.npz

It generalises to furniture never seen in training (docs/generalisation.md). Its file records
its training data, settings and the versions that made it, like every model file.

``general-hgb`` is boosted trees (the ``hgb`` kind, ``BoostingConfig()``) on the same 5000
episodes, the recommended recipe (docs/generalisation.md, "The recipe"): on furniture never
seen it is the better of the two (the ``generalisation`` experiment, seeds 0-2), at about
1.4 x ``general``'s prediction time and a fit of about four minutes on one thread:

.. code-block:: bash

    afford learn simple.zarr --learner hgb --cv 0 --out general-hgb.npz

``general``, linear, is the one ``--learn-online`` and the paper's own analyses (a margin
per behaviour, the relevant features) can use.

``rooms`` is boosted trees (the ``hgb`` kind, ``BoostingConfig()``) on those 5000 ``simple``
episodes and 1500 ``office`` episodes from poses near things and walls; ``rooms-svm`` is
``general``'s learner and settings on the same episodes (docs/generalisation.md, "Rooms:
walls, crowds and near poses", has their commands and what they are worth):

.. code-block:: bash

    afford learn simple.zarr office-near-500-s100.zarr office-near-1000-s1.zarr \
        --out rooms.npz --cv 0 --learner hgb
    afford learn simple.zarr office-near-500-s100.zarr office-near-1000-s1.zarr \
        --out rooms-svm.npz --cv 0

Furniture is in their training scenes, so they are not the furniture-generalisation model.
``rooms`` drives office rooms best (docs/navigation.md) and is ``afford navigate``'s default;
``rooms-svm`` is its default with ``--learn-online``, which updates linear models only.
``rooms`` drives with a margin threshold (:data:`NAVIGATION_MIN_MARGIN`; ``afford navigate
--min-margin``): a behaviour is afforded where its log-odds of success are above 1.5.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = [
    "GENERAL_DATASET_ID",
    "NAVIGATION_MIN_MARGIN",
    "PACKAGED_MODELS",
    "ROOMS_DATASET_IDS",
    "model_path",
    "navigation_min_margin",
]

#: Name -> file in ``afford/pretrained/``.
PACKAGED_MODELS: dict[str, str] = {
    "general": "general.npz",
    "general-hgb": "general-hgb.npz",
    "rooms": "rooms.npz",
    "rooms-svm": "rooms-svm.npz",
}

#: The ``dataset_id`` of the 5000 ``simple`` episodes of seed 0 that ``general`` and
#: ``general-hgb`` were learned from (``afford info simple.zarr`` prints it; the model files
#: record it as their training data).
GENERAL_DATASET_ID = "27e1f180b82d2292"

#: The ``dataset_id`` of each dataset ``rooms`` and ``rooms-svm`` were learned from, in order
#: (their files record them joined by ``+``): the 5000 ``simple`` episodes of seed 0, then 500
#: ``office`` episodes of seed 100 and 1000 of seed 1 (both ``start_clearance_m=0.35``,
#: ``start_wall_margin_m=0.05``).
ROOMS_DATASET_IDS: tuple[str, ...] = (GENERAL_DATASET_ID, "e7ee14fe9a0aaef9", "18128f94cad9da65")

#: The margin threshold each packaged model drives with by default (``afford navigate``; any
#: other model: 0, its own prediction). ``rooms``' margins are boosted trees' log-odds; the
#: aggressive robot, which takes the first afforded behaviour, acted mostly on its least sure
#: ones: in the 8 tuning rooms (docs/navigation.md) 39 of its 77 failed moves came from the
#: 114 of 851 moves with a margin under 1.5. Measured there, aggressive, threshold 0 / 1 / 2:
#: 13.1 / 8.1 / 7.8 failed moves per 100 m at 73.6 / 75.3 / 65.7 m a room; with the turn
#: budget (afford.sim.execution.rotation_budget_s), aggressive 1 / 1.25 / 1.5 / 1.75 / 2: 8.3 /
#: 7.1 / 6.7 / 6.1 / 6.9 at 74.1 / 74.2 / 76.5 / 73.9 / 70.3 m, cautious 2.9 with 1, 2.0 with 1.5;
#: 1.5 ships (the most distance, no failed recovery). The 8 rooms never tuned on measure it.
NAVIGATION_MIN_MARGIN: dict[str, float] = {"rooms": 1.5}

_FOLDER = Path(__file__).resolve().parents[1] / "pretrained"


def navigation_min_margin(model: str | os.PathLike | None) -> float:
    """The margin threshold to drive with ``model`` by default: :data:`NAVIGATION_MIN_MARGIN`
    for a packaged model's name (not a user's file of that name), else 0."""
    if model is None:
        return 0.0
    text = os.fspath(model)
    if text in NAVIGATION_MIN_MARGIN and model_path(text) != Path(text):
        return NAVIGATION_MIN_MARGIN[text]
    return 0.0


def model_path(path: str | os.PathLike) -> Path:
    """``path`` as a :class:`~pathlib.Path`, or the packaged model it names.

    A name of :data:`PACKAGED_MODELS` is the packaged file unless a file of that name exists
    (a user's own file always wins).
    """
    text = os.fspath(path)
    if text in PACKAGED_MODELS and not Path(text).exists():
        return _FOLDER / PACKAGED_MODELS[text]
    return Path(text)
