"""Shared by the experiment tests: one cache of datasets, models and sweeps for the session.

The quick-scale experiments ask for the same 300-episode hanging, ramp and gap datasets (and
the same default-body sweeps); exploring them once per test run instead of once per module is
most of what keeps these tests inside the suite's budget.
"""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def experiment_cache(tmp_path_factory):
    """A folder for :func:`afford.experiments.runner.run_experiment`'s ``data_dir``."""
    return tmp_path_factory.mktemp("experiment-data")
