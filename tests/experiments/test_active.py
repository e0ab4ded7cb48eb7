"""``active`` (issue 28): random and active exploration's learning curves. The pieces on
hand-made data, then end to end at quick scale (one setup, two rounds of 16: ~25 s of one
core), its datasets, a curve point and the episodes to match recomputed from the data."""

from __future__ import annotations

import dataclasses
import json
import shutil

import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.data.active import (
    DEFAULT_RESELECT_EVERY,
    DEFAULT_ROUND,
    block_candidates,
    exploration_settings,
)
from afford.data.records import RunConfig
from afford.errors import InputError
from afford.experiments.active import (
    GOAL_FRACTION,
    SAMPLERS,
    SIZES,
    across_seeds,
    active_scans,
    curve_point,
    episodes_to_match,
)
from afford.experiments.registry import EXPERIMENTS
from afford.experiments.runner import render_report, run_experiment
from afford.experiments.sweep_active import EXPERIMENT_POOL_FACTOR
from afford.io.datasets import open_dataset

QUICK = SIZES["quick"]


def _curve(accuracies: dict[int, float | None]) -> list[dict]:
    return [{"episodes": n, "accuracy": a} for n, a in accuracies.items()]


def test_episodes_to_match_is_the_first_measured_size_that_reaches_the_target():
    curve = _curve({250: 0.80, 500: 0.86, 1000: 0.85, 2000: 0.87})
    assert episodes_to_match(curve, 0.86) == 500
    assert episodes_to_match(curve, 0.865) == 2000
    assert episodes_to_match(curve, 0.88) is None
    # Equal up to the sums' last bits counts as reached; None (a constant behaviour's) never.
    assert episodes_to_match(curve, 0.86 + 1e-12) == 500
    assert episodes_to_match(_curve({10: None, 20: 0.5}), 0.5) == 20


@pytest.mark.parametrize(
    "episodes, round_size, pool", [(32, 16, 32), (5000, 256, 512), (100, 32, 48), (64, 16, 16)]
)
def test_active_scans_is_what_the_runs_blocks_scan(episodes, round_size, pool):
    settings = exploration_settings(
        "active", episodes=episodes, block_size=None, round_size=round_size, pool=pool
    )
    run = RunConfig(sampler="ramp", n_episodes=episodes, seed=0, block_size=settings.block_size)
    scanned = 0
    for block in range(run.n_blocks):
        round_index, candidates = block_candidates(settings, run, block)
        scanned += len(run.block_range(block)) if round_index == 0 else len(candidates)
    assert active_scans(episodes, round_size, pool) == scanned


@pytest.mark.parametrize(
    "change, field",
    [
        ({"setups": ("ramp", "ramp")}, "setups"),
        ({"setups": ("ramps",)}, "setups[0]"),
        ({"setups": ()}, "setups"),
        ({"curve_episodes": (32, 16)}, "curve_episodes"),
        ({"curve_episodes": (16, 16, 32)}, "curve_episodes"),
        ({"curve_episodes": (16, 31)}, "curve_episodes"),
        ({"pool": 8}, "pool"),
        ({"held_out_offset": -1}, "held_out_offset"),
        ({"n_relevant": (160, 160)}, "n_relevant"),
        ({"n_relevant": (0,)}, "n_relevant[0]"),
    ],
)
def test_a_bad_setting_is_an_input_error_naming_it(change, field):
    with pytest.raises(InputError) as caught:
        dataclasses.replace(QUICK, **change)
    assert caught.value.field == field


def test_registered_last_and_paper_scale_is_the_issues():
    assert list(EXPERIMENTS)[-1] == "active"
    paper = SIZES["paper"]
    assert paper.setups == tuple(SAMPLERS) and paper.curve_episodes[-1] == 5000
    # afford explore --strategy active's rounds and re-selection, the experiments' pool of two
    # rounds (their committed runs'; explore's default is 1.5), and a size at a third of 5000.
    assert (paper.round_size, paper.pool, paper.reselect_every) == (256, 512, 4)
    assert paper.pool == EXPERIMENT_POOL_FACTOR * paper.round_size
    assert paper.round_size == DEFAULT_ROUND and paper.reselect_every == DEFAULT_RESELECT_EVERY
    assert 5000 * GOAL_FRACTION - 1 < 1666 <= 5000 * GOAL_FRACTION


def test_paper_scale_learns_and_explores_as_each_setups_paper_experiment():
    """So the random and active runs are the datasets those experiments explore (one key)."""
    from afford.experiments import boundary, clutter, gaps, ramps
    from afford.experiments.sweep_active import active_settings

    paper = SIZES["paper"]
    mine = dict(zip(paper.setups, paper.n_relevant, strict=True))
    assert mine["clutter"] == clutter.SIZES["paper"].n_relevant
    assert mine["ramp"] == ramps.SIZES["paper"].n_relevant
    assert mine["gap"] == gaps.SIZES["paper"].n_relevant
    assert mine["boundary"] == boundary.SIZES["paper"].active_n_relevant
    for their_round, their_features, setup in (
        (ramps.SIZES["paper"].active_round, ramps.SIZES["paper"].n_relevant, "ramp"),
        (gaps.SIZES["paper"].active_round, gaps.SIZES["paper"].n_relevant, "gap"),
        (
            boundary.SIZES["paper"].active_round,
            boundary.SIZES["paper"].active_n_relevant,
            "boundary",
        ),
    ):
        theirs = active_settings(their_round, n_relevant=their_features, C=paper.C)
        assert theirs["scorer"].n_relevant == mine[setup]
        assert (theirs["round_size"], theirs["pool"], theirs["reselect_every"]) == (
            paper.round_size,
            paper.pool,
            paper.reselect_every,
        )
    assert paper.curve_episodes[-1] == ramps.SIZES["paper"].episodes == gaps.SIZES["paper"].episodes
    assert paper.curve_episodes[-1] == clutter.SIZES["paper"].episodes
    assert paper.curve_episodes[-1] == boundary.SIZES["paper"].episodes


# -- end to end ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def run(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("active")
    run_experiment("active", scale="quick", seed=0, out=out, data_dir=experiment_cache, workers=1)
    folder = out / "active"
    return folder, json.loads((folder / "results.json").read_text()), experiment_cache


def test_results_hold_the_episodes_to_match_per_setup(run):
    _, results, _ = run
    top = QUICK.curve_episodes[-1]
    assert list(results["episodes_to_match"]) == list(QUICK.setups)
    for row in results["setups"]:
        curves = row["curves"]
        assert [p["episodes"] for p in curves["random"]] == list(QUICK.curve_episodes)
        assert [p["episodes"] for p in curves["active"]] == list(QUICK.curve_episodes)
        target = curves["random"][-1]["accuracy"]
        assert row["target"] == {"episodes": top, "accuracy": target}
        match = results["episodes_to_match"][row["setup"]]
        assert match == row["episodes_to_match"]
        assert set(match) == {"random", "active"}
        # Random reaches its own final accuracy at the latest at its largest size.
        assert match["random"] is not None and match["random"] <= top
        assert match == {s: episodes_to_match(curves[s], target) for s in curves}
        if match["active"] is None:
            assert row["active_share"] is None and row["within_goal"] is None
        else:
            assert row["active_share"] == match["active"] / top
        # The first round is random in both runs: the same episodes, the same model.
        assert curves["active"][0] == curves["random"][0]


def test_the_datasets_are_random_active_and_a_held_out_stream(run):
    _, results, cache = run
    (row,) = results["setups"]
    data = {k: open_dataset(cache / "datasets" / name) for k, name in row["datasets"].items()}
    top = QUICK.curve_episodes[-1]
    assert data["random"].attrs["sampler"] == data["active"].attrs["sampler"] == "ramp"
    assert int(data["random"].done.sum()) == int(data["active"].done.sum()) == top
    assert int(data["held_out"].done.sum()) == QUICK.held_out_episodes
    exploration = data["active"].attrs["exploration"]
    assert exploration["strategy"] == "active"
    assert (exploration["round"], exploration["pool"]) == (QUICK.round_size, QUICK.pool)
    assert exploration["scorer"]["n_relevant"] == QUICK.n_relevant[0] == row["n_relevant"]
    assert data["random"].attrs.get("exploration") is None  # random: Algorithm 1
    # Round 0 of the active run is the random run's first round; the rest differ.
    seeds = {k: np.asarray(d.episode_seed) for k, d in data.items()}
    first = QUICK.round_size
    assert np.array_equal(seeds["active"][:first], seeds["random"][:first])
    assert not np.array_equal(seeds["active"][first:], seeds["random"][first:])
    # The held-out episodes come from a seed stream neither training run draws from.
    assert not set(seeds["held_out"]) & (set(seeds["random"]) | set(seeds["active"]))
    assert data["held_out"].attrs["seed"] == QUICK.held_out_offset


def test_a_curve_point_is_the_learner_on_the_first_episodes(run):
    _, results, cache = run
    (row,) = results["setups"]
    folder = cache / "datasets"
    n = QUICK.curve_episodes[-1]
    point = curve_point(
        (
            str(folder / row["datasets"]["active"]),
            n,
            str(folder / row["datasets"]["held_out"]),
            QUICK.n_relevant[0],
            QUICK.C,
        )
    )
    assert point == row["curves"]["active"][-1]
    outcomes = np.asarray(open_dataset(folder / row["datasets"]["active"]).outcomes[:n])
    assert point["mean_train_success_rate"] == pytest.approx(outcomes.mean())


def test_the_report_shows_only_results_and_re_renders_byte_for_byte(run, tmp_path):
    folder, results, _ = run
    report = (folder / "report.md").read_text()
    assert missing_numbers(report, results) == []
    assert "episodes: active" in report and results["figures"] == ["curves.png"]
    again = tmp_path / "active"
    again.mkdir()
    shutil.copy(folder / "results.json", again / "results.json")
    render_report(again)
    for name in ("report.md", "curves.png"):
        assert (again / name).read_bytes() == (folder / name).read_bytes(), name


def test_across_seeds_tables_every_setup(run):
    _, results, _ = run
    other = json.loads(json.dumps(results)) | {"seed": 1}
    text = across_seeds([results, other])
    assert "Over seeds 0, 1" in text
    for setup in QUICK.setups:
        assert f"| {setup} |" in text
