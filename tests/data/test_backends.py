"""The backends report every block once, in order, when it is written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from _explore_fakes import fake_episode

from afford.data import store
from afford.data.backends import run_serial
from afford.data.records import RunConfig
from afford.io.datasets import open_group


def _new_store(path: Path, run: RunConfig) -> None:
    layout = store.Layout.from_record(fake_episode(0, run))
    store.create_store(path, run, layout, store.make_attrs(run, layout, versions={}))


def test_run_serial_reports_every_block_once_after_writing_it(tmp_path):
    run = RunConfig(sampler="fake", seed=3, n_episodes=10, block_size=2)
    path = tmp_path / "serial.zarr"
    _new_store(path, run)
    episodes: list[int] = []
    blocks: list[int] = []
    outcomes: dict[int, np.ndarray] = {}

    def on_block(block: int, block_outcomes: np.ndarray) -> None:
        # The block's done marks are on disk when it is reported.
        group = open_group(path, mode="r")
        assert np.asarray(group["done"][:])[run.block_range(block).start], block
        blocks.append(block)
        outcomes[block] = np.asarray(block_outcomes)

    run_serial(path, run, range(5), fake_episode, episodes.append, on_block)
    assert blocks == [0, 1, 2, 3, 4]
    assert sum(episodes) == 10
    for block in blocks:
        expected = [fake_episode(k, run).outcomes for k in run.block_range(block)]
        np.testing.assert_array_equal(outcomes[block], np.stack(expected))
