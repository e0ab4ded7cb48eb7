"""The demo's report from its results: ``README.md`` and its figures, from the folder's
``results.json`` and the files it names (kept apart from the computing in
:mod:`afford.experiments.demo`).

``results.json`` holds the demo's summary (``summary.json``'s content), ``figures``, each new
scene's prediction rows (``predictions``) and ``data_files``: what :func:`render` reads beside
it, all of it files the demo writes anyway or small: ``model.npz`` (where the relevant features
look, Figure 8, and the scanner), per new scene its ``sceneNN.json``, ``sceneNN_range.npy`` and
``sceneNN_paths.npz`` (each behaviour's path, every control tick: too long for the results).
"""

from __future__ import annotations

import dataclasses
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.formatting import percent
from afford.experiments.registry import Rendered

__all__ = ["data_files", "figure_names", "render", "render_folder", "save_paths"]


def figure_names(stems: Sequence[str]) -> list[str]:
    """The figures :func:`render` writes for the new scenes ``stems``, in the report's order."""
    names = ["accuracy_cv.png", "accuracy_heldout.png", "relevance.png"]
    for stem in stems:
        names += [f"{stem}_predicted.png", f"{stem}_outcomes.png"]
    return names


def data_files(stems: Sequence[str]) -> list[str]:
    """The files beside ``results.json`` that :func:`render` reads, for the new scenes
    ``stems``."""
    names = ["model.npz"]
    for stem in stems:
        names += [f"{stem}.json", f"{stem}_range.npy", f"{stem}_paths.npz"]
    return names


def save_paths(path: Path, trajectories: Sequence[np.ndarray]) -> Path:
    """Write one scene's behaviour paths ((T, 3) arrays: x, y, yaw at each control tick) to
    ``path`` atomically: ``trajectory`` (all ticks, one behaviour after another) and
    ``ticks`` (each behaviour's count)."""
    from afford._files import atomic_write_bytes

    paths = [np.asarray(t, dtype=float).reshape(len(t), -1) for t in trajectories]
    buffer = io.BytesIO()
    np.savez_compressed(
        buffer,
        trajectory=np.concatenate(paths),
        ticks=np.array([len(p) for p in paths], dtype=np.int64),
    )
    return atomic_write_bytes(path, buffer.getvalue())


@dataclasses.dataclass(frozen=True)
class _Behaviour:
    """What :func:`afford.sim.plot.outcome_view` reads of a behaviour's result."""

    trajectory: np.ndarray
    success: bool


@dataclasses.dataclass(frozen=True)
class _Episode:
    """What :func:`afford.sim.plot.outcome_view` reads of an episode."""

    behaviours: tuple[_Behaviour, ...]


def _paths(path: Path) -> list[np.ndarray]:
    with np.load(path, allow_pickle=False) as stored:
        trajectory, ticks = stored["trajectory"], stored["ticks"]
    return np.split(trajectory, np.cumsum(ticks)[:-1])


def _check_files(results: Mapping[str, Any], folder: Path) -> None:
    from afford.errors import InputError

    missing = [name for name in results["data_files"] if not (folder / name).is_file()]
    if missing:
        shown = ", ".join(missing[:3]) + (", ..." if len(missing) > 3 else "")
        reason = f"lacks {shown}, which its results.json names (its data_files)"
        raise InputError("folder", str(folder), reason)


def render(results: Mapping[str, Any], folder: Path) -> Rendered:
    """The demo's report from ``results.json``'s content and the files it names in ``folder``:
    the figures written into ``folder``, ``README.md``'s text returned.

    Parameters
    ----------
    results : mapping
        ``results.json``'s content (as JSON holds it).
    folder : Path
        The report folder, holding ``results["data_files"]``.

    Returns
    -------
    Rendered
        ``markdown``: the whole ``README.md``; ``figures``: the PNG files written.

    Raises
    ------
    InputError
        A file of ``data_files`` missing from ``folder`` (before any figure is written).
    """
    from afford._files import atomic_savefig
    from afford.experiments.figures import save_accuracy_figure, save_relevance_figure
    from afford.io.models import read_model
    from afford.io.scenes import load_scene
    from afford.learning.plot import save_prediction_figure
    from afford.sim.plot import outcome_view

    folder = Path(folder)
    _check_files(results, folder)
    learned, evaluated = results["learn"], results["evaluate"]
    save_accuracy_figure(
        learned["behaviours"],
        folder / "accuracy_cv.png",
        title=f"5-fold cross-validation on {learned['n_samples']} episodes",
    )
    save_accuracy_figure(
        evaluated["behaviours"],
        folder / "accuracy_heldout.png",
        title=f"held-out run of {evaluated['n_samples']} episodes",
    )
    saved = read_model(folder / "model.npz")
    names = saved.provenance["behaviour_names"]
    save_relevance_figure(saved.model, folder / "relevance.png", names)
    _, scanner = saved.model.perception_configs()
    for scene, rows in zip(results["scenes"], results["predictions"], strict=True):
        stem = scene["scene"]
        image = np.load(folder / f"{stem}_range.npy", allow_pickle=False)
        save_prediction_figure(folder / f"{stem}_predicted.png", image, rows, scanner)
        paths = _paths(folder / f"{stem}_paths.npz")
        episode = _Episode(
            tuple(_Behaviour(t, bool(ok)) for t, ok in zip(paths, scene["actual"], strict=True))
        )
        figure = outcome_view(load_scene(folder / f"{stem}.json"), episode)
        atomic_savefig(folder / f"{stem}_outcomes.png", figure, dpi=130)
    return Rendered(
        markdown=markdown(results), figures=figure_names([s["scene"] for s in results["scenes"]])
    )


def render_folder(folder: str | Path) -> Rendered:
    """Rewrite a demo report's ``README.md`` and figures from its ``results.json`` (and the
    files it names) alone.

    Raises
    ------
    InputError
        No readable ``results.json`` in ``folder``, or a file it names missing.
    """
    from afford._files import atomic_write_text
    from afford.errors import InputError

    folder = Path(folder)
    try:
        results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        reason = f"holds no readable results.json ({error})"
        raise InputError("folder", str(folder), reason) from None
    rendered = render(results, folder)
    atomic_write_text(folder / "README.md", rendered.markdown)
    return rendered


def markdown(report: Mapping[str, Any]) -> str:
    """``README.md``: the scores per behaviour, the figures, each new scene."""
    learned, evaluated = report["learn"], report["evaluate"]
    config = report["config"]
    lines = [
        "# afford demo",
        "",
        f"The robot explored {report['train']['done']} random `{config['sampler']}` scenes "
        f"(seed {config['seed']}): in each it scanned, then tried its seven move behaviours "
        "(rotate -60..+60 deg, then drive 0.70 m) from the same start; the physics decided "
        f"each outcome. It then learned, per behaviour, ReliefF + a linear SVM on "
        f"{config['n_features']} of the 3900 range-image features (C = {config['C']:g}), and "
        f"was tested on {report['heldout']['done']} fresh episodes (seed {config['seed'] + 1}).",
        "",
        "| behaviour | success rate | CV accuracy | CV balanced | CV baseline | held-out "
        "accuracy | held-out balanced | held-out baseline |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for cv_row, ho_row in zip(learned["behaviours"], evaluated["behaviours"], strict=True):
        lines.append(
            f"| {cv_row['name']} | {percent(cv_row['success_rate'])} "
            f"| {percent(cv_row['accuracy'])} "
            f"| {percent(cv_row['balanced_accuracy'])} | {percent(cv_row['baseline'])} "
            f"| {percent(ho_row['accuracy'])} | {percent(ho_row['balanced_accuracy'])} "
            f"| {percent(ho_row['baseline'])} |"
        )
    cv_mean, ho_mean = learned["mean"], evaluated["mean"]
    lines += [
        f"| **mean** | | **{percent(cv_mean['accuracy'])}** "
        f"| {percent(cv_mean['balanced_accuracy'])}"
        f" | {percent(cv_mean['baseline'])} | **{percent(ho_mean['accuracy'])}** "
        f"| {percent(ho_mean['balanced_accuracy'])} | {percent(ho_mean['baseline'])} |",
        "",
        f"(The paper reports about 87 % from 5000 episodes; this demo learned from "
        f"{learned['n_samples']}.)",
        "",
        "![cross-validated accuracy](accuracy_cv.png)",
        "",
        "![held-out accuracy](accuracy_heldout.png)",
        "",
        "## Where the relevant features look (paper Figure 8)",
        "",
        "![relevance](relevance.png)",
        "",
    ]
    for s in report["scenes"]:
        marks = " ".join(
            ("afforded" if p else "not") + ("" if p == a else " (wrong)")
            for p, a in zip(s["predicted"], s["actual"], strict=True)
        )
        lines += [
            f"## {s['scene']}: {s['n_objects']} objects, {s['agree']} of 7 predicted right",
            "",
            f"Predicted, behaviours 0..6 (right turn to left turn): {marks}",
            "",
            f"![prediction]({s['scene']}_predicted.png) ![outcomes]({s['scene']}_outcomes.png)",
            "",
        ]
    timings = ", ".join(f"{k} {v:.1f}" for k, v in report["timings_s"].items())
    lines += [
        f"Wall time {report['wall_s']:.0f} s ({timings}). Versions: "
        + ", ".join(f"{k} {v}" for k, v in report["versions"].items())
        + ".",
        "",
    ]
    return "\n".join(lines)
