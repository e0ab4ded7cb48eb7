"""Figures 16-18 and the report of the ``parameters`` experiment (paper Appendix), from its
results alone (:func:`afford.experiments.parameters.render`): the representations and
environments are the results' own, so an old report draws as it was run.

Drawn with matplotlib's object API (:class:`matplotlib.figure.Figure`, saved atomically), so
importing or drawing never switches the process's backend.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from afford._files import atomic_savefig
from afford.experiments.formatting import percent
from afford.experiments.representations import OVERLAP

__all__ = ["parameters_markdown", "save_figure16", "save_figure17", "save_figure18"]

#: Figure 16's bars: row key, label, colour.
BARS = (
    ("best", "best", "tab:green"),
    ("median", "median", "tab:blue"),
    ("worst", "worst", "tab:red"),
)
#: Panel titles per environment.
PANELS = {"boxes": "(a) only boxes (hanging)", "simple": "(b) all simple objects (clutter)"}


def _pct(value: float | None) -> str:
    return percent(value, sign=False)


def save_figure16(
    rows: Sequence[Mapping[str, Any]], path: str | os.PathLike, *, configs: Sequence[str]
) -> None:
    """Figure 16: per representation, best / median / worst accuracy over the behaviours
    against ``n`` (bars, %), go-forward's as a black mark.

    Parameters
    ----------
    rows : sequence of mapping
        The results' ``figure16``.
    path : path
        The PNG written.
    configs : sequence of str
        The representations, one panel each, in order.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2.6 * len(configs), 3.4))
    low = min(100 * r["worst"] for r in rows)
    axes = fig.subplots(1, len(configs), sharey=True)
    for ax, config in zip(axes, configs, strict=True):
        mine = [r for r in rows if r["config"] == config]
        x = np.arange(len(mine))
        for k, (key, label, colour) in enumerate(BARS):
            ax.bar(
                x + (k - 1) * 0.27,
                [100 * r[key] for r in mine],
                width=0.27,
                color=colour,
                label=label,
            )
        forward = [np.nan if r["go_forward"] is None else 100 * r["go_forward"] for r in mine]
        ax.plot(x, forward, "k_", ms=9, mew=2, label="go-forward")
        ax.set_xticks(x, [str(r["n"]) for r in mine], fontsize=7)
        ax.set_xlabel("features n", fontsize=8)
        ax.set_title(config, fontsize=9)
        ax.set_ylim(max(0.0, np.floor(low / 5) * 5 - 5), 100)
        ax.grid(axis="y", lw=0.3)
    axes[0].set_ylabel("cross-validated accuracy (%)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="upper right", ncol=len(labels))
    fig.suptitle(
        "Figure 16: body-size data (hanging boxes), best / median / worst over the "
        "seven behaviours",
        fontsize=10,
    )
    fig.tight_layout()
    atomic_savefig(path, fig, dpi=110)


def save_figure17(
    rows: Sequence[Mapping[str, Any]], path: str | os.PathLike, *, configs: Sequence[str]
) -> None:
    """Figure 17: per environment, each behaviour's best accuracy (over n and C) for each
    representation, one group of bars per representation.

    Parameters
    ----------
    rows : sequence of mapping
        The results' ``figure17``.
    path : path
        The PNG written.
    configs : sequence of str
        The representations, one group of bars each, in order.
    """
    from matplotlib.figure import Figure

    envs = list(dict.fromkeys(r["environment"] for r in rows))
    fig = Figure(figsize=(11, 3.4 * len(envs)))
    low = min(100 * r["accuracy"] for r in rows)
    for e, env in enumerate(envs):
        ax = fig.add_subplot(len(envs), 1, e + 1)
        mine = [r for r in rows if r["environment"] == env]
        behaviours = list(dict.fromkeys(r["behaviour"] for r in mine))
        width = 0.8 / len(behaviours)
        for b, behaviour in enumerate(behaviours):
            acc = {r["config"]: 100 * r["accuracy"] for r in mine if r["behaviour"] == behaviour}
            x = np.arange(len(configs)) + (b - (len(behaviours) - 1) / 2) * width
            ax.bar(
                x,
                [acc.get(c, np.nan) for c in configs],
                width=width,
                label=behaviour,
                color=f"C{b}",
            )
        ax.set_xticks(np.arange(len(configs)), list(configs), fontsize=8)
        ax.set_ylim(max(0.0, np.floor(low / 5) * 5 - 5), 100)
        ax.set_ylabel("best accuracy (%)")
        ax.set_title(
            f"Figure 17{PANELS.get(env, env)}: best over n and C per behaviour", fontsize=9
        )
        ax.grid(axis="y", lw=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    atomic_savefig(path, fig, dpi=110)


def save_figure18(fig18: Mapping[str, Any], path: str | os.PathLike) -> None:
    """Figure 18: per environment, the 5 x 5-overlap accuracy against n per behaviour (thin),
    their mean (thick) and each behaviour's best n (dots).

    Parameters
    ----------
    fig18 : mapping
        The results' ``figure18`` (``curve``, ``mean``, ``best_n``, ``mean_best_n``).
    path : path
        The PNG written.
    """
    from matplotlib.figure import Figure

    envs = list(dict.fromkeys(r["environment"] for r in fig18["curve"]))
    fig = Figure(figsize=(5.2 * len(envs), 3.8))
    for e, env in enumerate(envs):
        ax = fig.add_subplot(1, len(envs), e + 1)
        mine = [r for r in fig18["curve"] if r["environment"] == env]
        behaviours = list(dict.fromkeys(r["behaviour"] for r in mine))
        for b, behaviour in enumerate(behaviours):
            pts = sorted((r["n"], 100 * r["accuracy"]) for r in mine if r["behaviour"] == behaviour)
            ax.plot(*zip(*pts, strict=True), "-", lw=0.9, color=f"C{b}", label=behaviour)
            best = next(
                r
                for r in fig18["best_n"]
                if r["environment"] == env and r["behaviour"] == behaviour
            )
            ax.plot(best["n"], 100 * best["accuracy"], "o", ms=5, color=f"C{b}")
        mean = sorted(
            (r["n"], 100 * r["mean_accuracy"]) for r in fig18["mean"] if r["environment"] == env
        )
        ax.plot(*zip(*mean, strict=True), "k-", lw=2.2, label="mean")
        ax.set_xscale("log")
        ax.set_xlabel("features n")
        ax.set_ylabel("cross-validated accuracy (%)")
        ax.set_title(
            f"Figure 18{PANELS.get(env, env)}, {OVERLAP}; mean best n "
            f"{fig18['mean_best_n'][env]:.1f}",
            fontsize=9,
        )
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    atomic_savefig(path, fig, dpi=110)


def parameters_markdown(results: Mapping[str, Any], sizes: Mapping[str, Any]) -> str:
    """The report's body: the choices, the representations, Figures 16-18's numbers, the
    Appendix's findings.

    Parameters
    ----------
    results : mapping
        The experiment's results (``results.json``): its representations and environments
        are the ones written.
    sizes : mapping
        The run's sizes (``results["sizes"]``).

    Returns
    -------
    str
        Markdown.
    """
    configs = [r["config"] for r in results["representations"]]
    environments = {env: e["paper"] for env, e in results["environments"].items()}
    C = ", ".join(f"{c:g}" for c in sizes["C_grid"])
    m = sizes["n_iterations"]
    relieff_m = "every training episode" if m == "all" else m
    lines = [
        "## What was run",
        "",
        "Environments: "
        + "; ".join(
            f"`{env}` = {paper}, `{results['datasets'][env]}` ({sizes[f'{env}_episodes']} episodes)"
            for env, paper in environments.items()
        )
        + ".",
        "",
        f"Per representation, behaviour and n: {sizes['cv']}-fold stratified cross-validation "
        f"of MinMax -> ReliefF (k = {results['n_neighbors']}, m = {relieff_m}) "
        f"-> linear SVM with C in {{{C}}}. A representation other than the dataset's own "
        "(5x5 overlap) has its features recomputed from the stored range images. The best "
        "over n and C is chosen on the same folds it is scored on, so Figure 17's and Figure 18's "
        "bests are optimistic, the more so the more grid points and the fewer episodes.",
        "",
        "| representation | layers | cells | features |",
        "|---|---:|---:|---:|",
    ]
    for r in results["representations"]:
        lines.append(f"| {r['config']} | {r['layers']} | {r['cells']} | {r['features']} |")
    lines += [
        "",
        "## Figure 16: body-size data, best / median / worst over the behaviours",
        "",
        "Accuracy (%) at each n (each behaviour at its best C); go-forward beside.",
        "",
        "| representation | n | best | median | worst | go-forward |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for r in results["figure16"]:
        lines.append(
            f"| {r['config']} | {r['n']} | {_pct(r['best'])} | {_pct(r['median'])} | "
            f"{_pct(r['worst'])} | {_pct(r['go_forward'])} |"
        )
    lines += ["", "![Figure 16](figure16.png)", ""]
    fig17 = results["figure17"]
    spread = {(r["environment"], r["config"]): r for r in results["spread"]}
    for env, paper in environments.items():
        mine = [r for r in fig17 if r["environment"] == env]
        behaviours = list(dict.fromkeys(r["behaviour"] for r in mine))
        cell = {(r["config"], r["behaviour"]): r for r in mine}
        lines += [
            f"## Figure 17 ({env}): {paper}",
            "",
            "Each behaviour's best accuracy (%) over n and C, its n in brackets; the "
            "mean, the worst and the range (best - worst, points) over the behaviours.",
            "",
            "| representation | "
            + " | ".join(f"`{b}`" for b in behaviours)
            + " | mean | worst | range |",
            "|---|" + "---:|" * (len(behaviours) + 3),
        ]
        for config in configs:
            if (env, config) not in spread:
                continue
            cells = [
                f"{_pct(cell[config, b]['accuracy'])} ({cell[config, b]['n']})"
                if (config, b) in cell
                else "-"
                for b in behaviours
            ]
            s = spread[env, config]
            lines.append(
                f"| {config} | "
                + " | ".join(cells)
                + f" | {_pct(s['mean'])} | {_pct(s['worst'])} | {_pct(s['range'])} |"
            )
        lines.append("")
    lines += [
        "![Figure 17](figure17.png)",
        "",
        f"## Figure 18: the best n per behaviour ({OVERLAP})",
        "",
        "| behaviour | " + " | ".join(f"{env}: best n | accuracy" for env in environments) + " |",
        "|---|" + "---:|---:|" * len(environments),
    ]
    best_n = {(r["environment"], r["behaviour"]): r for r in results["figure18"]["best_n"]}
    for behaviour in dict.fromkeys(r["behaviour"] for r in results["figure18"]["best_n"]):
        cells = [
            f"{best_n[env, behaviour]['n']} | {_pct(best_n[env, behaviour]['accuracy'])}"
            if (env, behaviour) in best_n
            else "- | -"
            for env in environments
        ]
        lines.append(f"| `{behaviour}` | " + " | ".join(cells) + " |")
    means = results["figure18"]["mean_best_n"]
    lines.append("| mean | " + " | ".join(f"{means[env]:.1f} | " for env in environments) + "|")
    lines += [
        "",
        "![Figure 18](figure18.png)",
        "",
        "## The Appendix's findings, here",
        "",
        "Each finding of the Appendix's text as a rule on the numbers above.",
        "",
        "| finding | holds here | our numbers |",
        "|---|---|---|",
    ]
    for f in results["findings"]:
        lines.append(f"| {f['finding']} | {'yes' if f['holds'] else 'no'} | {f['detail']} |")
    lines += ["", f"{results['findings_holding']} of {len(results['findings'])} hold."]
    return "\n".join(lines)
