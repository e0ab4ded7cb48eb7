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
import math
import os
import statistics
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from afford import versions
from afford._files import atomic_write_json, atomic_write_text, path_kind
from afford.errors import InputError
from afford.experiments.context import check_scale
from afford.experiments.formatting import format_value
from afford.experiments.registry import EXPERIMENTS, get_experiment
from afford.experiments.runner import SEED_LIMIT, run_experiment
from afford.experiments.written import Written
from afford.jsondata import json_ready

__all__ = ["MARKER", "aggregate_runs", "parse_seeds", "run_reproduce"]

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
        same = (out / "README.md").read_text(encoding="utf-8") == _readme(summary)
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
    summary = json_ready(
        {
            "scale": scale,
            "seeds": seeds,
            "only": None if only is None else names,
            "finished_only": finished_only,
            "experiments": {name: aggregate_runs(name, runs[name]) for name in names if runs[name]},
            "skipped": skipped,
            "missing": missing,
            "wall_s": round(time.perf_counter() - started, 1),
            "versions": versions(),
        },
        where="reproduce",
    )
    texts = {"results.json": json.dumps(summary, indent=2) + "\n", "README.md": _readme(summary)}
    # The README may have been edited while the experiments ran.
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
    return {**summary, "out": str(out)}


def aggregate_runs(name: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    """One experiment over its seeds: each headline row's mean, standard deviation and values
    (``runs``: each seed's ``results.json``, in seed order), its seeds, commands, wall times,
    first seed's figures, reports and, where it has one, its ``across_seeds`` part."""
    seeds = [int(r["seed"]) for r in runs]
    rows = []
    for i, head in enumerate(runs[0]["headline"]):
        values = [r["headline"][i]["ours"] for r in runs if i < len(r["headline"])]
        finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
        mean = statistics.fmean(finite) if finite else None
        # statistics' exact sums: equal values have a spread of exactly 0, not a rounding residue.
        spread = statistics.stdev(finite) if len(finite) > 1 else None
        rows.append(
            {
                "name": head["name"],
                "unit": head["unit"],
                "paper": head["paper"],
                "mean": mean,
                "std": spread,
                "values": values,
            }
        )
    first = runs[0]
    across = getattr(get_experiment(name).load(), "across_seeds", None)
    return {
        "seeds": seeds,
        "title": first["title"],
        "section": first["section"],
        "headline": rows,
        "commands": [r["command"] for r in runs],
        "wall_s": [r["wall_s"] for r in runs],
        "figures": [f"runs/seed-{seeds[0]}/{name}/{f}" for f in first["figures"]],
        "reports": [f"runs/seed-{s}/{name}/report.md" for s in seeds],
        "across_seeds": across(runs) if across is not None and len(runs) > 1 else None,
    }


def readme_header(summary: dict[str, Any]) -> str:
    """The title of a reproduction's README and the command that made it."""
    seeds = ", ".join(str(s) for s in summary["seeds"])
    packages = ", ".join(f"{k} {v}" for k, v in summary["versions"].items())
    return "\n".join(
        [
            "# afford: the paper's experiments, reproduced",
            "",
            f"Scale `{summary['scale']}`, seeds {seeds}. Ours: mean ± standard deviation over "
            "the seeds, then the value of each seed. Made by",
            "",
            "```",
            f"afford reproduce --scale {summary['scale']} --seeds {seeds.replace(' ', '')}"
            + ("" if not summary.get("only") else f" --only {','.join(summary['only'])}")
            + (" --finished-only" if summary.get("finished_only") else ""),
            "```",
            "",
            *(
                [f"Not finished yet, so not in this page: {', '.join(summary['missing'])}.", ""]
                if summary.get("missing")
                else []
            ),
            f"Versions: {packages}. Wall time of the experiments, summed over the seeds: "
            f"{_experiments_wall(summary):.0f} s (datasets explored inside an experiment "
            "count in its time; datasets it found in the cache do not). This call: "
            f"{summary['wall_s']:.0f} s (reports already complete are not rerun).",
            "",
        ]
    )


def _experiments_wall(summary: dict[str, Any]) -> float:
    return sum(sum(e["wall_s"]) for e in summary["experiments"].values())


def readme_section(
    name: str,
    entry: dict[str, Any],
    seeds: list[int],
    *,
    figures: bool = True,
    reports: bool = True,
) -> str:
    """One experiment's part of the README: its headline beside the paper's over the seeds
    (``entry["seeds"]``, its finished ones, where given; else ``seeds``)."""
    own = entry.get("seeds", seeds)
    lines = [f"## {name}: {entry['title']} ({entry['section']})", ""]
    if list(own) != list(seeds):
        lines += [f"Seeds finished: {', '.join(str(s) for s in own)}.", ""]
    lines += ["| quantity | paper | ours | per seed |", "|---|---:|---:|---|"]
    for row in entry["headline"]:
        ours = format_value(row["mean"], row["unit"])
        if row["std"] is not None:
            spread = 100 * row["std"] if row["unit"] == "%" else row["std"]
            ours += f" ± {spread:.2g}"
        per_seed = ", ".join(format_value(v, row["unit"]) for v in row["values"])
        lines.append(
            f"| {row['name']} | {format_value(row['paper'], row['unit'])} | {ours} | {per_seed} |"
        )
    lines.append("")
    if entry.get("across_seeds"):
        lines += [entry["across_seeds"].rstrip("\n"), ""]
    if figures:
        for figure in entry["figures"]:
            lines += [f"![{name}]({figure})", ""]
    walls = ", ".join(f"{w:.0f} s" for w in entry["wall_s"])
    if reports:
        pairs = zip(own, entry["reports"], strict=True)
        links = ", ".join(f"[seed {s}]({r})" for s, r in pairs)
        lines += [f"Reports: {links}. Wall time per seed: {walls}.", ""]
    else:
        lines += [f"Wall time per seed: {walls}.", ""]
    return "\n".join(lines)


def _readme(summary: dict[str, Any]) -> str:
    parts = [readme_header(summary)]
    for name, entry in summary["experiments"].items():
        parts.append(readme_section(name, entry, summary["seeds"]))
    return "\n".join(parts)
