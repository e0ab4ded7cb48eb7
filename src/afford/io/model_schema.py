"""The metadata of a model file as a schema: every field's type and range, validated whole.

A model file's checksum (:mod:`afford.io.models`) detects corruption and careless edits, but
anyone can recompute it, so it says nothing of the content: a file whose ``training`` is ``7``
or whose ``robot`` is ``5`` passes it. Before this schema such a file loaded and failed later,
deep in ``predict`` or ``navigate``, with an ``AttributeError``. So the metadata is validated
here as a whole, after the checksum and before anything is built from it, with the library
every config of afford is validated with (pydantic, through :func:`afford.validation.frozen`):
the nested configs are the configs' own classes (:class:`~afford.sim.robot.RobotSpec`,
:class:`~afford.perception.FeatureConfig`, the sensor of :func:`afford.sensors.sensor_from_dict`),
so a recorded robot or scanner is checked exactly as one given on the command line.

:func:`afford.io.models.save_model` validates what it is about to write with the same schema, so
no afford writes a file that an afford refuses to read.

The learning settings (``learning``, each behaviour's ``config``) are JSON objects here; which
class they are depends on the kind and version, and the builders of
:mod:`afford.io.model_linear` and :mod:`afford.io.model_trees` validate them as that class.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from afford.errors import InputError
from afford.perception.layout import FeatureConfig
from afford.sim.robot import RobotSpec
from afford.validation import (
    Bool,
    Field,
    Float,
    Int,
    NonNegativeInt,
    PositiveFloat,
    PositiveInt,
    Str,
    frozen,
    validate,
)

__all__ = ["MAX_BEHAVIOURS", "MAX_FEATURES", "ModelMetadata", "check_metadata"]

#: The most behaviours one model describes (the paper's has 7).
MAX_BEHAVIOURS = 256
#: The most features a model may read (the paper's layout has 3900).
MAX_FEATURES = 10_000_000

Name = Annotated[str, Field(min_length=1, max_length=200, strict=True)]
Json = dict[Str, Any]
#: A class label as scikit-learn keeps it (0 / 1 for afford's outcomes; any JSON scalar from
#: the Python API).
Label = Int | Bool | Float | Str


@frozen
class BehaviourMeta:
    """One behaviour of a model file (``behaviours[b]``).

    ``rotation_deg`` is None for a model of other behaviours than the paper's seven (learned
    from the Python API). ``C`` and ``n_features`` are version 1's settings; ``config`` and
    ``classes`` those of later versions; ``n_trees`` and ``n_nodes`` the ``hgb`` kind's sizes.
    """

    index: NonNegativeInt
    name: Name
    rotation_deg: Annotated[float, Field(ge=-360, le=360, strict=True, allow_inf_nan=False)] | None

    constant: Bool = False
    n_selected: NonNegativeInt
    classes: Annotated[tuple[Label, ...], Field(min_length=1, max_length=2)] | None = None
    config: Json | None = None
    C: PositiveFloat | None = None
    n_features: PositiveInt | None = None
    n_trees: NonNegativeInt | None = None
    n_nodes: NonNegativeInt | None = None


@frozen
class TrainingMeta:
    """What a model was learned from: the dataset's id, its size, per behaviour the counts of
    failed and afforded outcomes."""

    dataset_id: Str | None = None
    n_samples: NonNegativeInt | None = None
    class_counts: tuple[tuple[NonNegativeInt, NonNegativeInt], ...]


@frozen
class ChecksumMeta:
    """The file's checksum (verified before the schema is)."""

    algorithm: Literal["sha256"]
    hex: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$", strict=True)]


@frozen
class ModelMetadata:
    """A model file's metadata JSON (the table in :mod:`afford.io.models`), all of it."""

    format: Literal["afford-model"]
    schema_version: Literal[1, 2, 3]
    kind: Literal["svm", "hgb"] | None = None
    created_utc: Str | None = None
    versions: dict[Str, Str] | None = None
    n_features_in: Annotated[int, Field(gt=0, le=MAX_FEATURES, strict=True)]
    single_output: Bool = False
    behaviours: Annotated[tuple[BehaviourMeta, ...], Field(min_length=1, max_length=MAX_BEHAVIOURS)]
    learning: Json | None = None
    feature_config: FeatureConfig | None = None
    scanner: Json | None = None
    robot: RobotSpec | None = None
    training: TrainingMeta
    cv: tuple[Json | None, ...] | None = None
    search: tuple[Json | None, ...] | None = None
    checksum: ChecksumMeta | None = None

    def __post_init__(self) -> None:
        # The checks across fields: each list as long as the behaviours, each behaviour at its
        # place, the sensor valid as a sensor (its class depends on its ``kind``).
        k = len(self.behaviours)
        for b, info in enumerate(self.behaviours):
            if info.index != b:
                raise InputError(f"behaviours[{b}].index", info.index, f"must be {b}, its place")
        lists = {"training.class_counts": self.training.class_counts}
        lists.update({name: getattr(self, name) for name in ("cv", "search")})
        for name, values in lists.items():
            if values is not None and len(values) != k:
                raise InputError(
                    name, f"{len(values)} entries", f"must hold one per behaviour ({k})"
                )
        if self.single_output and k != 1:
            raise InputError(
                "single_output", True, f"a single-output model has 1 behaviour, not {k}"
            )
        if self.schema_version == 1 and k != 7:
            raise InputError("behaviours", f"{k} behaviours", "a version 1 file describes 7")
        if self.scanner is not None:
            from afford.sensors.spec import sensor_from_dict

            sensor_from_dict(self.scanner, where="scanner")


def check_metadata(metadata: Any) -> None:
    """Validate a model file's metadata as a whole.

    Raises
    ------
    InputError
        Naming the path to the first bad value (``training``, ``robot.scanner_height_m``,
        ``behaviours[2].rotation_deg``) and the value.
    """
    validate(ModelMetadata, metadata)
