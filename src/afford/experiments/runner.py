"""``afford experiment NAME``: run one registered experiment and write its report folder.

The report ``OUT/NAME/`` (``report.md``, ``results.json``, the figures) is built beside its
place and swapped in whole (:func:`afford.experiments.report.write_report`); the datasets,
models and sweeps it needs are cached under ``OUT/data/`` (or the given data folder) and shared
with the other experiments, so a killed run, run again, redoes only what was not finished.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any

from afford import versions
from afford._files import atomic_write_json, atomic_write_text
from afford.errors import InputError
from afford.experiments.context import ExperimentContext, check_scale
from afford.experiments.formatting import headline_table
from afford.experiments.registry import ExperimentOutput, get_experiment
from afford.experiments.report import write_report
from afford.jsondata import json_ready

__all__ = ["SEED_LIMIT", "experiment_command", "render_report", "run_experiment"]


def experiment_command(name: str, scale: str, seed: int) -> str:
    """The command line that reruns an experiment."""
    return f"afford experiment {name} --scale {scale} --seed {seed}"


#: Experiment seeds lie in ``[0, SEED_LIMIT)`` (``afford experiment --seed`` and
#: ``afford reproduce --seeds``); a seed names the run's datasets, sweeps and noise.
SEED_LIMIT = 2**32


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < SEED_LIMIT:
        raise InputError("--seed", seed, "must be an integer in [0, 2**32)")
    return seed


def _check_workers(workers: Any) -> int | None:
    """``workers`` if ``afford explore --workers`` would take it (None: the cores)."""
    from afford.data.preflight import plan_workers

    if workers is not None:
        plan_workers(workers)
    return workers


def run_experiment(
    name: str,
    *,
    scale: str = "quick",
    seed: int = 0,
    out: str | os.PathLike = "afford-experiments",
    workers: int | None = None,
    data_dir: str | os.PathLike | None = None,
    overwrite: bool = False,
    progress: Any = None,
) -> dict[str, Any]:
    """Run the experiment ``name`` and write ``out/name/``.

    Parameters
    ----------
    name : str
        A key of :data:`afford.experiments.registry.EXPERIMENTS`.
    scale : {"quick", "paper"}
    seed : int
        The one seed of the run, in [0, 2**32).
    out : path
        The folder of the report (``out/name``) and, by default, of the cache (``out/data``).
    workers : int, optional
        Processes (default: the cores).
    data_dir : path, optional
        The cache of datasets, models and sweeps (default ``out/data``).
    overwrite : bool
        Replace an earlier report of this experiment at ``out/name``.
    progress : callable, optional
        ``progress(done, total, message)``.

    Returns
    -------
    dict
        ``results.json``'s content, with ``report`` (the folder) and ``wall_s``.

    Raises
    ------
    InputError
        An unknown name or scale, a bad seed or worker count; ``out/name`` a folder afford did
        not write, or a report without ``overwrite`` (all before any work).
    """
    experiment = get_experiment(name)
    scale = check_scale(scale)
    seed = _check_seed(seed)
    workers = _check_workers(workers)
    module = experiment.load()  # a module that cannot run or render: refused before any work
    out = Path(out)
    data = Path(data_dir) if data_dir is not None else out / "data"
    report_dir = out / name
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "exists and is not a folder")
    if not out.parent.is_dir():
        raise InputError("--out", str(out), "its folder does not exist")
    out.mkdir(exist_ok=True)

    def build(folder: Path) -> dict[str, Any]:
        sizes = module.SIZES[scale].sizes()
        ctx = ExperimentContext(
            name=name,
            scale=scale,
            seed=seed,
            folder=folder,
            data_dir=data,
            sizes=sizes,
            workers=workers,
            progress=progress,
        )
        started = time.perf_counter()
        output: ExperimentOutput = module.run(ctx)
        wall = round(time.perf_counter() - started, 1)
        command = experiment_command(name, scale, seed)
        results = {
            "experiment": name,
            "title": experiment.title,
            "section": experiment.section,
            "scale": scale,
            "seed": seed,
            "sizes": sizes,
            "command": command,
            "wall_s": wall,
            "wall_parts_s": _wall_parts(ctx.wall_parts_s, wall),
            "versions": versions(),
            "headline": [
                {"name": h.name, "unit": h.unit, "ours": h.ours, "paper": h.paper}
                for h in output.headline
            ],
            "figures": [],  # render's, below (no render reads it); kept in this place
            **output.results,
        }
        results = json_ready(results, where="results")
        # From the results as results.json holds them, so that --render gives the same.
        rendered = module.render(json.loads(json.dumps(results)), folder)
        results["figures"] = list(rendered.figures)
        atomic_write_json(folder / "results.json", results)
        atomic_write_text(folder / "report.md", _report_markdown(results, rendered.markdown))
        return results

    results = write_report(
        report_dir,
        build,
        overwrite=overwrite,
        what=f"an afford {name} report",
        experiment=name,
    )
    return {**results, "report": str(report_dir)}


def render_report(folder: str | os.PathLike, *, name: str | None = None) -> dict[str, Any]:
    """Rewrite ``folder``'s ``report.md`` and figures from its ``results.json`` alone.

    Parameters
    ----------
    folder : path
        A report folder of :func:`run_experiment` (``OUT/NAME``).
    name : str, optional
        The experiment it must be (``afford experiment NAME --render DIR``).

    Returns
    -------
    dict
        ``report`` (the folder), ``experiment``, ``figures``, ``rendered_s``.

    Raises
    ------
    InputError
        No readable results.json, or another experiment's.
    """
    folder = Path(folder)
    started = time.perf_counter()
    source = folder / "results.json"
    try:
        results = json.loads(source.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        reason = f"holds no readable results.json ({error})"
        raise InputError("--render", str(folder), reason) from None
    if not isinstance(results, dict) or "experiment" not in results:
        raise InputError("--render", str(source), "is not an afford experiment's results")
    experiment = get_experiment(results["experiment"])
    if name is not None and name != experiment.name:
        raise InputError(
            "--render",
            str(folder),
            f"holds the {experiment.name} experiment's results, not {name}'s",
        )
    module = experiment.load()
    rendered = module.render(results, folder)
    atomic_write_text(folder / "report.md", _report_markdown(results, rendered.markdown))
    return {
        "report": str(folder),
        "experiment": experiment.name,
        "figures": list(rendered.figures),
        "rendered_s": round(time.perf_counter() - started, 2),
    }


def _report_markdown(results: dict[str, Any], body: str) -> str:
    sizes = ", ".join(f"{k} = {v}" for k, v in results["sizes"].items())
    packages = ", ".join(f"{k} {v}" for k, v in results["versions"].items())
    return "\n".join(
        [
            f"# {results['title']} ({results['section']})",
            "",
            f"Scale `{results['scale']}`, seed {results['seed']}. The paper's numbers beside ours "
            "(every number is in `results.json`):",
            "",
            headline_table(results["headline"]),
            "",
            body.strip(),
            "",
            "## How this was made",
            "",
            f"- command: `{results['command']}`",
            f"- sizes: {sizes}",
            f"- wall time: {results['wall_s']:.0f} s{_parts_text(results.get('wall_parts_s'))}",
            f"- versions: {packages}",
            "",
        ]
    )


def _wall_parts(parts: dict[str, float], wall: float) -> dict[str, float]:
    """The run's wall seconds by part (``ExperimentContext.wall_parts_s``: the context's own
    parts first, then any the experiment timed itself), ``other`` the rest (the experiment's
    own computing, its figures and report)."""
    known = ("explore", "learn", "sweep", "memo")
    order = [p for p in known if p in parts] + [p for p in parts if p not in known]
    rounded = {part: round(parts[part], 1) for part in order}
    rounded["other"] = round(max(0.0, wall - sum(parts.values())), 1)
    return rounded


def _parts_text(parts: dict[str, float] | None) -> str:
    """`` (explore 12 s, ...)``; nothing for results written before the parts were timed."""
    if parts is None:
        return ""
    return " (" + ", ".join(f"{part} {value:.0f} s" for part, value in parts.items()) + ")"
