"""``afford reproduce``: every registered experiment over several seeds, and one README.

``OUT/runs/seed-S/NAME/`` holds each experiment's report for seed ``S``; ``OUT/data/`` the
datasets, models and sweeps they share; ``OUT/README.md`` (and ``OUT/results.json``) the paper's
numbers beside ours, as mean and spread over the seeds, with the command, versions and wall
time. A killed ``reproduce`` run again with the same arguments skips the reports already
complete (same experiment, scale, seed and versions) and resumes the cached work of the rest.

The marker ``OUT/.afford-reproduce.json`` keeps the SHA-256 of every file ``reproduce`` wrote
(:mod:`afford.experiments.written`): the README, the results and each report it ran. A file it
did not write, or one changed since (a note added to the README, an edited report), is the
user's: it is never replaced without ``overwrite`` (``--overwrite``), checked before any work.
A folder of an older afford, whose marker has no checksums, counts its README and results as
``reproduce``'s only if the README is exactly what its results give.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from afford import versions
from afford._files import atomic_write_json, atomic_write_text, path_kind
from afford.errors import InputError
from afford.experiments.context import check_scale
from afford.experiments.index import (
    RECORD_KEYS,
    aggregate_runs,
    render_index,
    render_readme,
    summarise,
)
from afford.experiments.registry import EXPERIMENTS, get_experiment
from afford.experiments.runner import SEED_LIMIT, run_experiment
from afford.experiments.written import Written

__all__ = ["MARKER", "aggregate_runs", "parse_seeds", "render_reproduction", "run_reproduce"]

#: Marks a folder as an ``afford reproduce`` folder, and records its scale.
MARKER = ".afford-reproduce.json"


def parse_seeds(text: Any) -> list[int]:
    """``"0,1,2"`` as ``[0, 1, 2]``; InputError on ``--seeds`` for anything else."""
    if isinstance(text, list | tuple):
        items = list(text)
    elif isinstance(text, str):
        items = [part.strip() for part in text.split(",")]
    else:
        raise InputError("--seeds", text, "must be a comma-separated list of seeds, e.g. 0,1,2")
    seeds: list[int] = []
    for item in items:
        try:
            seed = int(item)
        except (TypeError, ValueError):
            raise InputError(
                "--seeds", text, f"{item!r} is not an integer; expected e.g. 0,1,2"
            ) from None
        if not 0 <= seed < SEED_LIMIT:
            raise InputError("--seeds", text, f"seed {seed} is not in [0, 2**32)")
        if seed in seeds:
            raise InputError("--seeds", text, f"seed {seed} is given twice")
        seeds.append(seed)
    if not seeds:
        raise InputError("--seeds", text, "must name at least one seed")
    return seeds


def _named(name: str) -> str:
    """An experiment of ``--only``, refused naming ``--only`` (the registry names NAME, the
    argument of ``afford experiment``)."""
    try:
        return get_experiment(name).name
    except InputError as error:
        raise InputError("--only", error.value, error.reason) from None


def _check_out(out: Path, scale: str) -> dict[str, Any] | None:
    """The marker of the reproduction at ``out`` (None: there is none yet)."""
    kind = path_kind(out)
    if kind is None:
        return None
    if kind != "folder":
        raise InputError("--out", str(out), f"exists and is a {kind}, not a reproduce folder")
    marker = out / MARKER
    if path_kind(marker) != "regular file":
        if any(out.iterdir()):
            raise InputError(
                "--out", str(out), f"exists and is not an afford reproduce folder (no {MARKER})"
            )
        return None
    try:
        recorded = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        raise InputError("--out", str(out), f"its {MARKER} is unreadable") from None
    if not isinstance(recorded, dict) or recorded.get("scale") != scale:
        theirs = recorded.get("scale") if isinstance(recorded, dict) else None
        raise InputError(
            "--scale", scale, f"{out} holds a reproduction at scale {theirs!r}; use another --out"
        )
    return recorded


def _written(out: Path, recorded: dict[str, Any] | None) -> Written:
    """What ``reproduce`` wrote at ``out``, from its marker's checksums.

    An older afford's marker has none: its README and results count as written by
    ``reproduce`` only if the README is what the results give (an edited one is not), and its
    complete reports (:func:`afford.experiments.report.foreign_report`) as they are.
    """
    if recorded is not None and "files" in recorded:
        return Written(out, recorded["files"])
    written = Written(out)
    if recorded is None:
        return written
    try:
        summary = json.loads((out / "results.json").read_text(encoding="utf-8"))
        same = (out / "README.md").read_text(encoding="utf-8") == render_readme(summary)
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError):
        same = False
    if same:
        written.record("results.json")
        written.record("README.md")
    from afford.experiments.report import foreign_report

    for report in sorted((out / "runs").glob("seed-*/*")):
        if report.is_dir() and foreign_report(report) is None:
            written.record_folder(report.relative_to(out).as_posix())
    return written


def _save_marker(out: Path, scale: str, written: Written) -> None:
    atomic_write_json(
        out / MARKER, {"format": "afford-reproduce", "scale": scale, "files": written.as_json()}
    )


def _files_under(out: Path, folder: str) -> list[str]:
    """The files under ``out/folder``, relative to ``out`` (none if it does not exist)."""
    root = out / folder
    return sorted(
        p.relative_to(out).as_posix() for p in root.rglob("*") if p.is_file() or p.is_symlink()
    )


def _finished(folder: Path, name: str, scale: str, seed: int) -> dict[str, Any] | None:
    """The results of a complete report of this experiment, scale, seed and versions, or None."""
    path = folder / "results.json"
    if not (folder / ".afford-report.json").is_file() or not path.is_file():
        return None
    try:
        results = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    now = versions()
    same = (
        isinstance(results, dict)
        and results.get("experiment") == name
        and results.get("scale") == scale
        and results.get("seed") == seed
        and all(results.get("versions", {}).get(k) == now.get(k) for k in ("afford", "mujoco"))
    )
    return results if same else None


def run_reproduce(
    *,
    scale: str = "quick",
    seeds: Sequence[int] = (0, 1, 2),
    out: str | os.PathLike = "afford-reproduction",
    workers: int | None = None,
    only: Sequence[str] | None = None,
    progress: Any = None,
    finished_only: bool = False,
    overwrite: bool = False,
) -> dict[str, Any]:
    """Run every registered experiment (or ``only`` these) for each seed; write ``out/README.md``.

    With ``finished_only`` nothing is run: the README is written from the reports already
    complete, each experiment over the seeds it has, and names the runs still missing (an
    interim README of a reproduction run in pieces).

    A file at ``out`` that ``reproduce`` did not write, or that changed since it wrote it (the
    README, the results, a report it would rerun), is replaced only with ``overwrite``.

    Raises
    ------
    InputError
        Bad ``scale``, ``seeds``, ``only``; ``out`` not a reproduce folder, or of another
        scale; a file of the user's that would be replaced (all before any work).

    Returns
    -------
    dict
        ``out/results.json``: per experiment, the headline rows with the paper's value and the
        mean, standard deviation and values of ours over its seeds; the runs skipped as already
        complete; with ``finished_only`` the runs ``missing``; wall times; versions.
    """
    scale = check_scale(scale)
    seeds = parse_seeds(list(seeds))
    names = list(EXPERIMENTS) if only is None else [_named(n) for n in only]
    out = Path(out)
    recorded = _check_out(out, scale)
    if finished_only and recorded is None:
        raise InputError("--out", str(out), "holds no reproduction to write a README from")
    written = _written(out, recorded)
    done = {
        (name, seed): _finished(out / "runs" / f"seed-{seed}" / name, name, scale, seed)
        for name in names
        for seed in seeds
    }
    # Every file this run may replace, checked before any work: the README, the results and
    # the reports it will rerun.
    rerun = (
        [] if finished_only else [f"runs/seed-{s}/{n}" for (n, s), r in done.items() if r is None]
    )
    written.check(
        ["README.md", "results.json"] + [f for r in rerun for f in _files_under(out, r)],
        overwrite=overwrite,
    )
    out.mkdir(parents=True, exist_ok=True)
    _save_marker(out, scale, written)
    started = time.perf_counter()
    runs: dict[str, list[dict[str, Any]]] = {name: [] for name in names}
    skipped: list[str] = []
    missing: list[str] = []
    for name in names:
        for seed in seeds:
            folder = out / "runs" / f"seed-{seed}"
            finished = done[(name, seed)]
            if finished is not None:
                skipped.append(f"{name} seed {seed}")
                runs[name].append(finished)
                continue
            if finished_only:
                missing.append(f"{name} seed {seed}")
                continue
            report = f"runs/seed-{seed}/{name}"
            # Again just before: the report may have been edited while others ran.
            written.check(_files_under(out, report), overwrite=overwrite)
            folder.mkdir(parents=True, exist_ok=True)
            results = run_experiment(
                name,
                scale=scale,
                seed=seed,
                out=folder,
                workers=workers,
                data_dir=out / "data",
                overwrite=(folder / name).exists(),
                progress=progress,
            )
            written.record_folder(report)
            _save_marker(out, scale, written)
            runs[name].append(results)
    if not any(runs.values()):
        raise InputError("--out", str(out), "has no finished report of these experiments and seeds")
    record = {
        "scale": scale,
        "seeds": seeds,
        "only": None if only is None else names,
        "finished_only": finished_only,
        "skipped": skipped,
        "missing": missing,
        "wall_s": round(time.perf_counter() - started, 1),
        "versions": versions(),
    }
    summary = summarise(record, runs)
    # The README may have been edited while the experiments ran.
    _write_index(out, scale, written, render_index(summary), overwrite=overwrite)
    return {**summary, "out": str(out)}


def _write_index(
    out: Path, scale: str, written: Written, texts: dict[str, str], *, overwrite: bool
) -> None:
    """Write the index's files (:func:`~afford.experiments.index.render_index`) into ``out``,
    none of them the user's (without ``overwrite``), keeping their checksums in the marker."""
    written.check(texts, overwrite=overwrite)
    for name, text in texts.items():
        # Recorded before the write and after it: a run killed between the two leaves either
        # content recognised as reproduce's.
        written.expect(name, text.encode("utf-8"))
    _save_marker(out, scale, written)
    for name, text in texts.items():
        atomic_write_text(out / name, text)
        written.record(name)
    _save_marker(out, scale, written)


def render_reproduction(
    folder: str | os.PathLike,
    *,
    publish: str | os.PathLike | None = None,
    overwrite: bool = False,
) -> dict[str, Any]:
    """Rewrite a reproduction's index from its runs' results alone; run nothing.

    ``folder/results.json`` is read for the record of the call that made it (scale, seeds,
    ``--only``, the runs skipped and missing, its wall time and versions) and for which seeds
    of which experiments it holds; their ``runs/seed-S/NAME/results.json`` give the rest
    (:func:`~afford.experiments.index.summarise`). ``results.json`` and ``README.md`` are
    rewritten from them (:func:`~afford.experiments.index.render_index`) and, with
    ``publish``, the page and its figures (:func:`~afford.experiments.publish.render_page`):
    byte for byte what the call that made them wrote, unless the results or the rendering
    changed since. The reports themselves are left as they are (``afford experiment NAME
    --render DIR`` rewrites one).

    Parameters
    ----------
    folder : path
        A reproduce folder (``afford reproduce --render DIR``).
    publish : path, optional
        The folder of the published page (``--publish DIR``).
    overwrite : bool
        Replace a README, results or page changed since afford wrote it.

    Returns
    -------
    dict
        The summary, with ``out`` (the folder), ``rendered_s`` and, with ``publish``,
        ``published`` (the page and figures written).

    Raises
    ------
    InputError
        On ``--render``: not a reproduce folder, no readable summary, a run it lists missing
        or another's; on ``--publish`` as :func:`~afford.experiments.publish.check_publish`; a
        file of the user's that would be replaced (all before anything is written).
    """
    from afford.experiments.publish import check_publish, first_reports, render_page, write_page

    started = time.perf_counter()
    out = Path(folder)
    recorded = _read_json(out / MARKER, "is not an afford reproduce folder (no readable marker)")
    stored = _read_json(out / "results.json", "holds no readable results.json of a reproduction")
    try:
        scale = check_scale(stored["scale"])
        record = {key: stored[key] for key in RECORD_KEYS if key in stored}
        runs = {}
        for name, entry in stored["experiments"].items():
            if name not in EXPERIMENTS:
                reason = f"its results.json lists {name!r}, not a registered experiment"
                raise InputError("--render", str(out), reason)
            seeds = entry.get("seeds", stored["seeds"])
            runs[name] = [_run_results(out, name, int(seed)) for seed in seeds]
        summary = summarise(record, runs)
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        reason = f"its results.json is not a reproduction's summary ({error!r})"
        raise InputError("--render", str(out), reason) from None
    if not isinstance(recorded, dict) or recorded.get("scale") != scale:
        raise InputError("--render", str(out), f"its {MARKER} is not of scale {scale!r}")
    texts = render_index(summary)
    written = _written(out, recorded)
    written.check(texts, overwrite=overwrite)
    done: dict[str, Any] = {**summary, "out": str(out)}
    if publish is not None:
        docs = check_publish(publish, out, overwrite=overwrite, out_flag="--render")
        page = render_page(summary, first_reports(out, summary))
        # Its figures are checked before it or the index is written.
        done["published"] = write_page(docs, page, overwrite=overwrite)
    _write_index(out, scale, written, texts, overwrite=overwrite)
    done["rendered_s"] = round(time.perf_counter() - started, 2)
    return done


def _read_json(path: Path, reason: str) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        raise InputError("--render", str(path.parent), reason) from None


def _run_results(out: Path, name: str, seed: int) -> dict[str, Any]:
    """The ``results.json`` of experiment ``name``'s seed ``seed`` under ``out``."""
    folder = out / "runs" / f"seed-{seed}" / name
    results = _read_json(folder / "results.json", "holds no readable results.json")
    if not isinstance(results, dict) or (results.get("experiment"), results.get("seed")) != (
        name,
        seed,
    ):
        raise InputError("--render", str(folder), f"does not hold {name}'s results of seed {seed}")
    return results
