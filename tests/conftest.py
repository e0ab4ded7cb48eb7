"""Shared by the whole suite: one cache of datasets, models and sweeps for the session.

The quick-scale experiments ask for the same 300-episode hanging, ramp and gap datasets (and
the same default-body sweeps), and the navigation tests for the quick clutter model; exploring
them once per test run instead of once per module is most of what keeps these tests inside the
suite's budget.
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: The slow tier (physics at scale, experiments end to end, exploration runs): tests/slow.txt,
#: made from a full run's durations by tests/make_slow_list.py. ``pytest -m "not slow"`` runs
#: the rest, the inner loop; plain ``pytest`` (CI) runs everything.
SLOW = frozenset(
    line.strip()
    for line in (Path(__file__).with_name("slow.txt")).read_text().splitlines()
    if line.strip() and not line.startswith("#")
)


#: Whole modules in the slow tier: their module-scoped fixtures run an experiment at quick
#: scale, explore a dataset or drive a room, so any one of their tests pays for it.
SLOW_MODULES = frozenset(
    {
        "tests/data/test_explore_real.py",
        "tests/envs/test_hand_made_rooms.py",
        "tests/envs/test_navigate_cli.py",
        "tests/envs/test_recovery_goals.py",
        "tests/io/test_sensor_real.py",
        # afford live as its own process on loopback DDS: seconds a node to start.
        "tests/live/test_live_node.py",
        *(
            f"tests/experiments/{path.name}"
            for path in Path(__file__).with_name("experiments").glob("test_*.py")
            # The machinery's, the re-rendering's, reproduce's edits' and its re-rendering's
            # tests run no experiment.
            if path.name
            not in (
                "test_machinery.py",
                "test_render.py",
                "test_bands.py",
                "test_reproduce_edits.py",
                "test_reproduce_render.py",
            )
        ),
    }
)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.nodeid in SLOW or item.nodeid.split("::")[0] in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)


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

    sizes = SIZES["quick"].sizes()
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
