"""``afford learn``, ``afford evaluate``, ``afford predict``: files in, the domain, text out.

Glue only: datasets open through :func:`afford.io.datasets.open_dataset`, model files through
:mod:`afford.io.models`, range images through :func:`afford.io.range_images.load_range_image`
(a raw 720 x 720 scan is down-scaled there); what is computed is :mod:`afford.learning`'s, the
picture :mod:`afford.learning.plot`'s; the text for people is rendered here.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

from afford.commands.flags import named_as_flags
from afford.commands.messages import literal
from afford.commands.options import JsonFlag
from afford.commands.outputs import check_outputs
from afford.commands.sensor_io import check_range_input
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.io.datasets import open_dataset
from afford.io.range_images import load_range_image
from afford.validation import from_dict

if TYPE_CHECKING:
    from afford.learning import BoostingConfig, LearningConfig

__all__ = [
    "register",
    "MIN_EPISODES",
    "parse_iterations",
    "config_from_flags",
    "load_training_data",
    "check_perception_attrs",
    "learn_command",
    "evaluate_command",
    "predict_command",
    "render_learn",
    "render_evaluate",
    "render_predict",
]

#: Fewest done episodes ``learn`` accepts (5-fold cross-validation needs a few per class).
MIN_EPISODES = 10


def parse_iterations(value: int | str | None) -> int | str | None:
    """ReliefF's m from the command line: a positive integer, or "all"."""
    if isinstance(value, str) and value != "all":
        try:
            value = int(value)
        except ValueError:
            raise InputError("--iterations", value, "must be a positive integer or 'all'") from None
    if isinstance(value, int) and (isinstance(value, bool) or value < 1):
        raise InputError("--iterations", value, "must be a positive integer or 'all'")
    return value


#: The flag of each LearningConfig field, to name it in errors as the user typed it.
FLAGS = {
    "n_relevant": "--features",
    "C": "--C",
    "solver": "--solver",
    "n_iterations": "--iterations",
    "random_state": "--seed",
    "false_afforded_cost": "--false-afforded-cost",
}


#: The SVM kind's flags and their defaults: with ``--learner hgb`` another value is refused.
SVM_FLAGS = {
    "--features": 320,
    "--C": 250.0,
    "--solver": "liblinear",
    "--iterations": "1000",
    "--false-afforded-cost": 1.0,
}


def config_from_flags(
    *,
    features: int,
    C: float,
    solver: str,
    iterations: str,
    seed: int,
    false_afforded_cost: float = 1.0,
    learner: str = "svm",
    tree_features: int | None = None,
    tree_models: int | None = None,
) -> LearningConfig | BoostingConfig:
    """The config of ``afford learn``'s flags; errors name the flag.

    ``learner`` ``"svm"`` (the paper's): a :class:`LearningConfig`; ``"hgb"``: a
    :class:`BoostingConfig` seeded with ``seed``, on ReliefF's ``tree_features`` most relevant
    features per behaviour (``--tree-features``; None: every feature), averaging
    ``tree_models`` models stopped early on their own splits (``--tree-models``; None: one),
    its other settings the defaults, and the SVM's flags refused unless left at their
    defaults (``--tree-features`` and ``--tree-models`` are refused with ``svm``).

    Raises
    ------
    InputError
        ``--learner`` not one of :data:`afford.learning.LEARNERS`, an SVM flag given with
        ``hgb``, or a bad value (naming its flag).
    """
    from afford.learning import BoostingConfig, LearningConfig
    from afford.learning.config import LEARNERS

    if learner not in LEARNERS:
        raise InputError("--learner", learner, f"must be one of {', '.join(LEARNERS)}")
    if learner != "hgb":
        for flag, value in (("--tree-features", tree_features), ("--tree-models", tree_models)):
            if value is not None:
                raise InputError(flag, value, "applies to --learner hgb only")
    if learner == "hgb":
        given = {
            "--features": features,
            "--C": C,
            "--solver": solver,
            "--iterations": iterations,
            "--false-afforded-cost": false_afforded_cost,
        }
        for flag, value in given.items():
            if value != SVM_FLAGS[flag]:
                raise InputError(flag, value, "applies to --learner svm only, not hgb")
        names = {"random_state": "--seed", "n_relevant": "--tree-features"}
        with named_as_flags({**names, "n_models": "--tree-models"}):
            return BoostingConfig(
                random_state=seed,
                n_relevant=tree_features,
                n_models=1 if tree_models is None else tree_models,
            )
    with named_as_flags(FLAGS):
        return LearningConfig(
            n_relevant=features,
            C=C,
            solver=solver,
            n_iterations=parse_iterations(iterations),
            random_state=seed,
            false_afforded_cost=false_afforded_cost,
        )


def load_training_data(dataset_path: str | os.PathLike) -> dict[str, Any]:
    """Features, outcomes and attributes of a dataset's done episodes.

    Returns
    -------
    dict
        ``X`` (n, F) float32, ``Y`` (n, k) int8 0/1, ``attrs`` (the dataset's attributes),
        ``n_total`` (episodes the dataset holds room for).

    Raises
    ------
    InputError
        If the dataset cannot be opened, or its done episodes hold outcomes other than 0/1 or
        non-finite features.
    """
    dataset = open_dataset(dataset_path)
    done = np.asarray(dataset.done, dtype=bool)
    X = np.asarray(dataset.features)[done]
    Y = np.asarray(dataset.outcomes)[done]
    if Y.ndim != 2:
        raise InputError("dataset", str(dataset_path), f"outcomes of shape {Y.shape}")
    if Y.size and not np.isin(Y, (0, 1)).all():
        raise InputError("dataset", str(dataset_path), "done episodes hold outcomes other than 0/1")
    if X.size and not np.isfinite(X).all():
        raise InputError("dataset", str(dataset_path), "done episodes hold non-finite features")
    return {"X": X, "Y": Y.astype(np.int8), "attrs": dict(dataset.attrs), "n_total": done.size}


def check_perception_attrs(dataset_path: str | os.PathLike, attrs: dict[str, Any]) -> None:
    """Refuse a dataset whose ``feature_config``, ``scanner`` or ``robot`` attribute is
    malformed.

    The model records them, and ``predict`` rebuilds them from it: a malformed one would give a
    model that every prediction refuses (the model file's schema refuses it, so
    :func:`~afford.io.models.save_model` would after the fit), so it is refused before the fit.

    Raises
    ------
    InputError
        Field ``dataset``, the dataset's path, and the attribute's path in the reason.
    """
    from afford.perception import FeatureConfig
    from afford.sim.robot import RobotSpec

    checks = (("feature_config", FeatureConfig), ("scanner", ScannerSpec), ("robot", RobotSpec))
    for name, kind in checks:
        value = attrs.get(name)
        if value is None:
            continue
        try:
            from_dict(kind, value, where=name)
        except InputError as error:
            raise InputError(
                "dataset",
                str(dataset_path),
                f"has a malformed attribute {error.field}: {error.reason}",
            ) from None


def load_training_sets(paths: Sequence[str | os.PathLike]) -> dict[str, Any]:
    """:func:`load_training_data` of several datasets, their episodes together.

    The datasets must agree on what a model records of them (behaviours, feature layout,
    scanner, robot); the joined ``dataset_id`` is theirs joined by ``+``, in order.

    Raises
    ------
    InputError
        Field ``dataset``, the path of the first dataset that differs from the first one.
    """
    sets = [load_training_data(path) for path in paths]
    first = sets[0]["attrs"]
    for path, data in zip(paths[1:], sets[1:], strict=True):
        for key in ("behaviour_names", "feature_config", "scanner", "robot"):
            if data["attrs"].get(key) != first.get(key):
                raise InputError(
                    "dataset", str(path), f"has another {key} than {paths[0]}: learn them apart"
                )
    if len(sets) == 1:
        return sets[0]
    attrs = dict(first)
    attrs["dataset_id"] = "+".join(str(d["attrs"].get("dataset_id")) for d in sets)
    return {
        "X": np.concatenate([d["X"] for d in sets]),
        "Y": np.concatenate([d["Y"] for d in sets]),
        "attrs": attrs,
        "n_total": sum(d["n_total"] for d in sets),
    }


def learn_command(
    dataset_path: str | os.PathLike | Sequence[str | os.PathLike],
    out_path: str | os.PathLike,
    *,
    config: LearningConfig | BoostingConfig | None = None,
    search: bool = False,
    cv: int = 5,
    overwrite: bool = False,
    progress: Callable[[str], None] | None = None,
    workers: int | None = None,
) -> dict[str, Any]:
    """Learn every behaviour's model from a dataset and write the model file.

    The kind of model is ``config``'s: a :class:`LearningConfig` (or None) the paper's ``svm``,
    a :class:`BoostingConfig` ``hgb`` (no ``search``).

    Parameters
    ----------
    dataset_path : path, or a sequence of paths
        An exploration dataset, or several learned from together (:func:`load_training_sets`).
    out_path : path
        The model file to write (``.npz``, :mod:`afford.io.models`).
    config, search, cv, progress
        See :func:`afford.learning.learn`.
    overwrite : bool
        Replace an existing model file.
    workers : int, optional
        ``hgb`` only: processes of the trees' fits (``--workers``; default: the cores this
        process may run on). The model does not depend on it.

    Returns
    -------
    dict (JSON-ready)
        ``model``, ``dataset``, ``dataset_id``, ``n_samples``, ``search``, ``cv``,
        ``learner`` (``kind`` and the resolved ``config``), ``behaviours`` (see
        :class:`afford.learning.LearnResult`), ``mean``, ``seconds``.
    """
    from afford.io.models import save_model
    from afford.learning import BoostingConfig, LearningConfig, learn
    from afford.learning.config import check_iterations
    from afford.learning.jobs import check_n_jobs

    started = time.perf_counter()
    boosted = isinstance(config, BoostingConfig)
    if workers is not None and not boosted:
        raise InputError("--workers", workers, "applies to --learner hgb only")
    n_jobs = -1 if workers is None else check_n_jobs(workers, "--workers")
    if search and boosted:
        raise InputError(
            "--search", "--learner hgb", "searches the SVM's n and C: only with --learner svm"
        )
    # The output (its folder writable too) before the fit: a fit can take minutes.
    check_outputs({"--out": out_path}, overwrite=overwrite)
    if isinstance(cv, bool) or not isinstance(cv, int) or cv < 0 or cv == 1:
        raise InputError("--cv", cv, "must be 0 (no cross-validation) or at least 2")
    if search and cv < 2:
        raise InputError("--cv", cv, "--search needs cross-validation: at least 2 folds")
    paths = [dataset_path] if isinstance(dataset_path, str | os.PathLike) else list(dataset_path)
    if not paths:
        raise InputError("DATA", "", "give at least one dataset")
    data = load_training_sets(paths)
    X, Y, attrs = data["X"], data["Y"], data["attrs"]
    check_perception_attrs(paths[0], attrs)
    # ReliefF's m against the data, before the fit: a huge m ran for tens of minutes.
    if not boosted:
        check_iterations(config or LearningConfig(), X.shape[0], field="--iterations")
    if X.shape[0] < MIN_EPISODES:
        raise InputError(
            "dataset",
            ", ".join(map(str, paths)),
            f"has {X.shape[0]} done episodes; need {MIN_EPISODES}",
        )
    result = learn(
        X,
        Y,
        config=config,
        search=search,
        cv=cv,
        names=attrs.get("behaviour_names"),
        feature_config=attrs.get("feature_config"),
        scanner=attrs.get("scanner"),
        robot=attrs.get("robot"),
        dataset_id=attrs.get("dataset_id"),
        progress=progress,
        n_jobs=n_jobs if boosted else None,
    )
    save_model(result.model, out_path, provenance=result.provenance, overwrite=overwrite)
    return {
        "model": str(out_path),
        "dataset": str(paths[0]) if len(paths) == 1 else [str(p) for p in paths],
        "dataset_id": attrs.get("dataset_id"),
        "n_samples": int(X.shape[0]),
        "search": bool(search),
        "cv": cv,
        "learner": result.provenance["learner"],
        "behaviours": result.behaviours,
        "mean": result.mean,
        "seconds": round(time.perf_counter() - started, 3),
    }


def evaluate_command(
    model_path: str | os.PathLike, dataset_path: str | os.PathLike
) -> dict[str, Any]:
    """Held-out accuracy, balanced accuracy and confusion per behaviour of a model file.

    Returns
    -------
    dict (JSON-ready)
        ``model``, ``dataset``, ``dataset_id``, ``training_dataset_id``, ``same_as_training``
        (the figures are then not held-out), ``n_samples``, ``behaviours``, ``mean``.
    """
    from afford.io.models import read_model
    from afford.learning import evaluate

    saved = read_model(model_path)
    data = load_training_data(dataset_path)
    attrs = data["attrs"]
    try:
        result = evaluate(
            saved.model,
            data["X"],
            data["Y"],
            feature_config=attrs.get("feature_config"),
            names=saved.provenance["behaviour_names"],
        )
    except InputError as error:
        # The domain names the data by its shape; the user knows it by its path.
        raise InputError(error.field, str(dataset_path), error.reason) from None
    training_id = (saved.provenance.get("training") or {}).get("dataset_id")
    return {
        "model": str(model_path),
        "dataset": str(dataset_path),
        "dataset_id": attrs.get("dataset_id"),
        "training_dataset_id": training_id,
        "same_as_training": training_id is not None and training_id == attrs.get("dataset_id"),
        **result,
    }


def predict_command(
    model_path: str | os.PathLike,
    range_path: str | os.PathLike,
    *,
    png: str | os.PathLike | None = None,
    overwrite: bool = False,
    field: str = "INPUT",
) -> dict[str, Any]:
    """Afforded or not, and the margin, per behaviour, for one range image file.

    Parameters
    ----------
    model_path : path
        A model file.
    range_path : path
        A ``.npy`` range image in metres: down-scaled (360 x 360) or a raw scan (720 x 720).
    png : path, optional
        Also draw the image with the behaviours' headings (green afforded, red not).
    overwrite : bool
        Replace an existing ``png``.
    field : str
        What errors about the image name it: ``afford predict``'s argument, INPUT.

    Returns
    -------
    dict (JSON-ready)
        ``model``, ``image``, ``behaviours`` (``name``, ``rotation_deg``, ``afforded``,
        ``margin``), ``n_features_computed``, ``png``.
    """
    from afford.io.models import read_model
    from afford.learning import predict

    check_outputs({"--png": png}, overwrite=overwrite)
    saved = read_model(model_path)
    scanner_dict = saved.model.scanner
    scanner = ScannerSpec() if scanner_dict is None else from_dict(ScannerSpec, scanner_dict)
    image = load_range_image(range_path, scanner, field=field).image
    # Refused at the input, naming it, rather than by the features as "range image".
    check_range_input(image, scanner, str(range_path))
    result = predict(
        saved.model,
        image,
        names=saved.provenance["behaviour_names"],
        rotations_deg=saved.provenance["rotation_deg"],
    )
    out = {"model": str(model_path), "image": str(range_path), **result, "png": None}
    if png is not None:
        from afford.learning.plot import save_prediction_figure

        save_prediction_figure(png, image, result["behaviours"], scanner)
        out["png"] = str(png)
    return out


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def render_learn(result: dict[str, Any]) -> str:
    """``afford learn``'s result as a table for people."""
    boosted = (result.get("learner") or {}).get("kind") == "hgb"
    head = "boosted trees" if boosted else "search" if result["search"] else "fixed n and C"
    trees = (result.get("learner") or {}).get("config", {})
    if boosted and trees.get("n_relevant") is not None:
        head += f" on ReliefF's {trees['n_relevant']} most relevant features"
    if boosted and trees.get("n_models", 1) > 1:
        head += f", the mean of {trees['n_models']} models"
    lines = [
        f"{result['model']}: {result['n_samples']} episodes of {result['dataset_id']}, {head}, "
        f"{result['cv']}-fold cross-validated accuracy",
        f"{'behaviour':<16}{'n':>5}{'trees' if boosted else 'C':>7}{'success':>9}"
        f"{'accuracy':>10}{'balanced':>10}{'baseline':>10}",
    ]
    for row in result["behaviours"]:
        second = row["n_trees"] if boosted else row["C"]
        lines.append(
            f"{row['name']:<16}{row['n_selected']:>5}{second:>7g}{row['success_rate']:>9.3f}"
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


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford learn`` and ``afford evaluate`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command("learn")
    def learn_(
        data: Annotated[
            list[str],
            typer.Argument(metavar="DATA...", help="Exploration datasets, learned together."),
        ],
        out: Annotated[str, typer.Option(help="Model file to write (.npz, docs/learning.md).")],
        features: Annotated[
            int, typer.Option("--features", help="Relevant features per behaviour (ReliefF top n).")
        ] = 320,
        cost: Annotated[float, typer.Option("--C", help="SVM cost C.")] = 250.0,
        search: Annotated[
            bool, typer.Option(help="Choose n and C per behaviour by cross-validation (5.1).")
        ] = False,
        cv: Annotated[int, typer.Option(help="Cross-validation folds (0: none).")] = 5,
        solver: Annotated[
            str, typer.Option(help="liblinear (default, fast) or libsvm.")
        ] = "liblinear",
        iterations: Annotated[
            str,
            typer.Option(
                help="ReliefF samples m (the paper: 1000; at most max(episodes, 1000)), or 'all'."
            ),
        ] = "1000",
        seed: Annotated[int, typer.Option(help="Seed of ReliefF's draws and the folds.")] = 0,
        false_afforded_cost: Annotated[
            float,
            typer.Option(help="SVM weight of a failed outcome against an afforded one (1: paper)."),
        ] = 1.0,
        learner: Annotated[
            str, typer.Option(help="svm (the paper's) or hgb (boosted trees).")
        ] = "svm",
        tree_features: Annotated[
            int | None,
            typer.Option(
                help="hgb: fit each behaviour's trees on ReliefF's N most relevant features "
                "(the SVM's selection at N; default: every feature)."
            ),
        ] = None,
        tree_models: Annotated[
            int | None,
            typer.Option(
                help="hgb: average K models per behaviour, each stopped early on its own "
                "validation split (default: one)."
            ),
        ] = None,
        workers: Annotated[
            int | None,
            typer.Option(
                help="hgb: processes of the trees' fits (default: cores); the model does not "
                "depend on it."
            ),
        ] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace an existing model file.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Learn the seven behaviours' models (Algorithm 2); print cross-validated accuracy."""
        flags = dict(features=features, C=cost, solver=solver, iterations=iterations, seed=seed)
        config = config_from_flags(
            **flags,
            false_afforded_cost=false_afforded_cost,
            learner=learner,
            tree_features=tree_features,
            tree_models=tree_models,
        )
        result = learn_command(
            data,
            out,
            config=config,
            search=search,
            cv=cv,
            overwrite=overwrite,
            progress=lambda message: console.print(literal(message), soft_wrap=True),
            workers=workers,
        )
        emit(result, as_json, lambda r: print(render_learn(r)))

    @app.command("evaluate")
    def evaluate_(
        model: Annotated[str, typer.Argument(metavar="MODEL", help="A model file.")],
        data: Annotated[str, typer.Argument(metavar="DATA", help="An exploration dataset.")],
        as_json: JsonFlag = False,
    ) -> None:
        """Accuracy, balanced accuracy and confusion per behaviour of a model on a dataset."""
        emit(evaluate_command(model, data), as_json, lambda r: print(render_evaluate(r)))
