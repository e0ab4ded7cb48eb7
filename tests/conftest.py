"""Shared by the whole suite: one cache of datasets, models and sweeps for the session.

The quick-scale experiments ask for the same 300-episode hanging, ramp and gap datasets (and
the same default-body sweeps), and the navigation tests for the quick clutter model; exploring
them once per test run instead of once per module is most of what keeps these tests inside the
suite's budget.
"""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def experiment_cache(tmp_path_factory):
    """A folder for :func:`afford.experiments.runner.run_experiment`'s ``data_dir``."""
    return tmp_path_factory.mktemp("experiment-data")


@pytest.fixture(scope="session")
def quick_clutter_model(experiment_cache):
    """The model file of the ``navigation`` experiment at quick scale: the clutter model of
    200 episodes (explored and learned once, in the shared cache, as the experiment does)."""
    from afford.experiments.context import ExperimentContext
    from afford.experiments.navigation import SIZES

    sizes = SIZES["quick"]
    ctx = ExperimentContext(
        name="navigation",
        scale="quick",
        seed=0,
        folder=experiment_cache,
        data_dir=experiment_cache,
        sizes=sizes,
        workers=2,
    )
    dataset = ctx.dataset("clutter", sizes["episodes"])
    learned = ctx.learned(dataset, n_relevant=sizes["n_relevant"], C=sizes["C"], cv=sizes["cv"])
    return learned.path
