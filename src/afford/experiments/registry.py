"""The registry of the paper's experiments (and those that go beyond it).

Each experiment is a module of :mod:`afford.experiments` (with helpers beside it) with

* its config: a frozen dataclass of :mod:`afford.experiments.config` (the sizes of its datasets
  and sweeps, validated), and ``SIZES``: ``{"quick": config, "paper": config}``, one per scale;
* ``run(ctx) -> ExperimentOutput``: all the computing, from an
  :class:`~afford.experiments.context.ExperimentContext` (whose ``sizes`` is the scale's config
  as JSON data): its results (JSON-ready, every number the report shows) and its headline;
* ``render(results, folder) -> Rendered``: the report from ``results.json`` alone, pure: its
  figures written into ``folder`` and the Markdown body. The runner renders every report this
  way, from the results as ``results.json`` holds them, and ``afford experiment NAME --render
  DIR`` rewrites one in seconds (a wording fix needs no physics);
* optionally ``across_seeds(runs) -> str``: Markdown that only several seeds give (a table of
  every variant's spread, say), from each seed's ``results.json`` in seed order; ``afford
  reproduce`` puts it in the experiment's part of its README when it has two seeds or more.

A module without ``SIZES`` for both scales, ``run`` or ``render`` is refused when it is loaded
(one :class:`~afford.errors.InputError`). Modules are imported only when their experiment runs,
so ``afford experiment --list`` is quick.
"""

from __future__ import annotations

import dataclasses
import importlib
from typing import Any

from afford.errors import InputError

__all__ = [
    "EXPERIMENTS",
    "Experiment",
    "ExperimentOutput",
    "Headline",
    "Rendered",
    "get_experiment",
]


@dataclasses.dataclass(frozen=True, kw_only=True)
class Headline:
    """One number of an experiment beside the paper's (a row of ``reproduce``'s table).

    Attributes
    ----------
    name : str
        What it is (``"go-forward accuracy"``).
    unit : str
        ``"%"``, ``"deg"``, ``"cm"``, ``"m"``, ``""``.
    ours : float or None
        Measured in this run.
    paper : float or None
        The paper's value (None where the paper gives none).
    """

    name: str
    unit: str
    ours: float | None
    paper: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class ExperimentOutput:
    """What an experiment's ``run`` returns: what it computed (its report is ``render``'s).

    Attributes
    ----------
    results : dict
        Every number of the report (JSON data); ``results.json`` holds it with the run's
        ``experiment``, ``scale``, ``seed``, ``sizes``, ``versions`` and ``figures`` (those
        ``render`` wrote).
    headline : list of Headline
        The numbers ``afford reproduce`` puts beside the paper's, averaged over seeds.
    """

    results: dict[str, Any]
    headline: list[Headline]


@dataclasses.dataclass(frozen=True, kw_only=True)
class Rendered:
    """What an experiment's ``render`` returns: the body of ``report.md`` (the runner adds the
    title, the headline table, the command, versions and wall time) and the figures it wrote."""

    markdown: str
    figures: list[str]


@dataclasses.dataclass(frozen=True, kw_only=True)
class Experiment:
    """A registered experiment: its name, where it is in the paper (``section``, e.g.
    ``"paper 5.2.2, Table 1"``), its title and its module."""

    name: str
    section: str
    title: str
    module: str

    def load(self) -> Any:
        """The experiment's module, with ``SIZES`` (a config per scale), ``run`` and ``render``.

        Raises
        ------
        InputError
            On ``NAME``: the module lacks one of them (refused before any work, in one line).
        """
        from afford.experiments.config import ExperimentConfig
        from afford.experiments.context import SCALES

        module = importlib.import_module(self.module)
        sizes = getattr(module, "SIZES", None)
        if not isinstance(sizes, dict) or set(sizes) != set(SCALES):
            missing = f"SIZES for {' and '.join(SCALES)}"
        elif not all(isinstance(c, ExperimentConfig) for c in sizes.values()):
            missing = "SIZES of ExperimentConfig instances (afford.experiments.config)"
        else:
            names = ("run", "render")
            missing = " or ".join(n for n in names if not callable(getattr(module, n, None)))
        if missing:
            raise InputError("NAME", self.name, f"its module {self.module} has no {missing}")
        return module


EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        Experiment(
            name="clutter",
            section="paper 5.1",
            title="Traversability among clutter: accuracy per behaviour",
            module="afford.experiments.clutter",
        ),
        Experiment(
            name="body-size",
            section="paper 5.2.1, Figure 6",
            title="Body size: hanging boxes and the collision boundary",
            module="afford.experiments.body_size",
        ),
        Experiment(
            name="ramps",
            section="paper 5.2.2, Table 1",
            title="Ramps: critical slopes for climb-ability",
            module="afford.experiments.ramps",
        ),
        Experiment(
            name="gaps",
            section="paper 5.2.3, Table 2",
            title="Gaps: critical widths for cross-ability",
            module="afford.experiments.gaps",
        ),
        Experiment(
            name="boundary",
            section="paper 7.2, Figure 15",
            title="Boxes at the collision boundary: accuracy against the number of features",
            module="afford.experiments.boundary",
        ),
        Experiment(
            name="bodies",
            section="beyond the paper, after 5.2",
            title="Several bodies: affordances scale with the body",
            module="afford.experiments.bodies",
        ),
        Experiment(
            name="navigation",
            section="paper 5.5, Figures 10-13",
            title="Navigation in office rooms: aggressive and cautious against baselines",
            module="afford.experiments.navigation",
        ),
        Experiment(
            name="economy",
            section="paper 5.3, Figure 8, Table 4",
            title="Perceptual economy: accuracy against the number of features, where and what",
            module="afford.experiments.economy",
        ),
        Experiment(
            name="objects",
            section="paper 5.4.1, Table 3",
            title="Generalisation to object types never interacted with (go-forward)",
            module="afford.experiments.objects",
        ),
        Experiment(
            name="furniture",
            section="paper 5.4.2",
            title="Furniture never seen: the clutter model on tables and a chair",
            module="afford.experiments.furniture_transfer",
        ),
        Experiment(
            name="selection",
            section="paper 7.1-7.2, Table 5, Figure 14, Table 6",
            title="A wrapper (sequential forward selection) beside ReliefF, and eight setups",
            module="afford.experiments.selection",
        ),
        Experiment(
            name="parameters",
            section="paper Appendix, Figures 16-18",
            title="Grid resolution, overlapping layers and the number of features",
            module="afford.experiments.parameters",
        ),
        Experiment(
            name="learners",
            section="beyond the paper, after 5.1",
            title="The paper's learner beside stronger ones, on the same folds",
            module="afford.experiments.learners",
        ),
        Experiment(
            name="generalisation",
            section="after paper 5.4.2",
            title="From simple objects to furniture never seen: each cause measured",
            module="afford.experiments.generalisation",
        ),
        Experiment(
            name="rooms",
            section="after paper 5.5",
            title="Where the shipped model errs in office rooms, and the single-object situations",
            module="afford.experiments.rooms",
        ),
        Experiment(
            name="active",
            section="beyond the paper, issue 28",
            title="Active exploration against random: held-out accuracy against interactions",
            module="afford.experiments.active",
        ),
    )
}


def get_experiment(name: Any) -> Experiment:
    """The experiment called ``name``; InputError (field ``NAME``) for an unknown one."""
    if not isinstance(name, str) or name not in EXPERIMENTS:
        raise InputError(
            "NAME", name, f"unknown experiment; expected one of {', '.join(EXPERIMENTS)}"
        )
    return EXPERIMENTS[name]
