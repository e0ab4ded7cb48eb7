"""Active exploration without physics: its checks, the plan of rounds and pools, the scoring.

The runs themselves (MuJoCo episodes) are in test_active_real.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from _explore_fakes import run_fake

from afford.data import active
from afford.data.active import (
    ActiveSettings,
    block_candidates,
    candidate_seed,
    exploration_settings,
    round_blocks,
)
from afford.data.records import RunConfig, episode_seed
from afford.data.scoring import RoundModel, fit_round_model, refit_behaviour
from afford.data.selection import choose
from afford.data.store import dataset_id
from afford.errors import InputError
from afford.learning.config import LearningConfig
from afford.learning.pipeline import BehaviourClassifier, BehaviourModel


def settings(round_size=8, pool=16, block_size=4, reselect_every=2) -> ActiveSettings:
    return ActiveSettings(
        round_size=round_size,
        pool=pool,
        reselect_every=reselect_every,
        block_size=block_size,
        scorer=LearningConfig(n_relevant=5),
    )


def run_config(n: int, block_size: int, exploration=None) -> RunConfig:
    return RunConfig(
        sampler="clutter", seed=7, n_episodes=n, block_size=block_size, exploration=exploration
    )


# -- a random run is Algorithm 1, as before strategies existed --------------------------------


def test_a_random_run_keeps_its_identity_and_attributes(tmp_path):
    # This fake run's dataset_id, computed by the tree before --strategy existed.
    summary = run_fake(tmp_path / "a.zarr")
    assert summary["dataset_id"] == "f5601254289cd36a" and summary["strategy"] == "random"
    again = run_fake(tmp_path / "b.zarr", strategy="random")
    assert again["dataset_id"] == summary["dataset_id"]
    from afford.data import open_dataset

    ds = open_dataset(tmp_path / "b.zarr")
    assert "exploration" not in ds.attrs and ds.exploration == {"strategy": "random"}
    assert ds.rounds() is None and "active" not in dict(ds.group.groups())


def test_the_active_settings_are_part_of_the_identity():
    plain = run_config(16, 4)
    chosen = run_config(16, 4, exploration=settings().to_attrs())
    assert "exploration" not in plain.identity()
    assert dataset_id(plain) != dataset_id(chosen)
    other = run_config(16, 4, exploration=settings(pool=12).to_attrs())
    assert dataset_id(other) != dataset_id(chosen)


def test_active_refuses_a_custom_episode_function(tmp_path):
    with pytest.raises(InputError, match="active exploration runs afford's episodes"):
        run_fake(tmp_path / "x.zarr", strategy="active", round_size=3)
    assert not (tmp_path / "x.zarr").exists()


# -- the checks before any work ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("strategy", "options", "field", "value"),
    [
        ("greedy", {}, "--strategy", "greedy"),
        ("random", {"pool": 8}, "--pool", 8),
        ("random", {"round_size": 8}, "--round", 8),
        ("random", {"reselect_every": 2}, "--reselect-every", 2),
        ("active", {"round_size": 0}, "--round", 0),
        ("active", {"round_size": 8, "pool": 0}, "--pool", 0),
        ("active", {"round_size": 8, "pool": 4}, "--pool", 4),
        ("active", {"round_size": 8, "reselect_every": 0}, "--reselect-every", 0),
        ("active", {"round_size": True}, "--round", True),
        ("active", {"round_size": 2.5}, "--round", 2.5),
        ("active", {"round_size": 12}, "--episodes", 20),
        ("active", {}, "--episodes", 20),
        ("active", {"round_size": 10, "block_size": 4}, "--round", 10),
        ("active", {"round_size": 8, "scorer": LearningConfig(n_relevant=None)}, "scorer", None),
    ],
)
def test_bad_options_name_their_flag(strategy, options, field, value):
    options = {"block_size": None, **options}
    with pytest.raises(InputError) as error:
        exploration_settings(strategy, episodes=20, **options)
    assert error.value.field == field
    if value is not None:
        assert error.value.value == value


def test_defaults_and_the_block_size_an_active_run_takes():
    chosen = exploration_settings("active", episodes=5000, block_size=None)
    # The pool is the round and half as much again (the cost goal; docs/exploration.md).
    assert (chosen.round_size, chosen.pool, chosen.reselect_every) == (256, 384, 4)
    assert exploration_settings("active", episodes=40, block_size=None, round_size=5).pool == 7
    assert exploration_settings("active", episodes=2, block_size=None, round_size=1).pool == 1
    assert chosen.block_size == 16 and chosen.scorer == LearningConfig()
    assert (
        exploration_settings("active", episodes=40, block_size=None, round_size=20).block_size == 4
    )
    assert exploration_settings("active", episodes=40, block_size=5, round_size=20).block_size == 5
    assert exploration_settings("random", episodes=40, block_size=None) is None


def test_settings_round_trip_through_the_attributes():
    chosen = settings()
    attrs = chosen.to_attrs()
    assert attrs["strategy"] == "active" and ActiveSettings.from_attrs(attrs) == chosen


# -- the plan ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("n", "round_size", "pool", "block_size"),
    [(16, 8, 16, 4), (16, 8, 8, 4), (20, 8, 13, 4), (30, 8, 21, 2), (17, 8, 16, 4), (9, 3, 7, 3)],
)
def test_each_rounds_pool_is_shared_out_among_its_blocks(n, round_size, pool, block_size):
    chosen = settings(round_size=round_size, pool=pool, block_size=block_size)
    run = run_config(n, block_size)
    for r in range(active.n_rounds(chosen, n)):
        blocks = round_blocks(chosen, run, r)
        episodes = sum(len(run.block_range(b)) for b in blocks)
        assert episodes == len(range(r * round_size, min(n, (r + 1) * round_size)))
        start = 0
        for block in blocks:
            found, candidates = block_candidates(chosen, run, block)
            assert found == r and candidates.start == start
            assert len(candidates) >= len(run.block_range(block))
            start = candidates.stop
        # A full round scans exactly its pool; a short last one its share, at least a round.
        expected = pool if episodes == round_size else -(-pool * episodes // round_size)
        assert start == expected >= episodes


def test_candidate_seeds_are_their_own():
    seeds = {candidate_seed(7, r, j) for r in range(1, 4) for j in range(64)}
    assert len(seeds) == 3 * 64
    assert not seeds & {episode_seed(7, k) for k in range(10_000)}
    assert candidate_seed(7, 1, 0) == candidate_seed(7, 1, 0) != candidate_seed(8, 1, 0)


def test_choose_keeps_the_smallest_scores_in_pool_order():
    scores = np.array([0.5, 0.1, np.inf, 0.1, 2.0, 0.05])
    assert choose(scores, 3).tolist() == [1, 3, 5]
    assert choose(np.full(6, np.inf), 2).tolist() == [0, 1]


def test_widest_stage_counts_blocks_per_round():
    chosen = settings(round_size=8, pool=16, block_size=4)
    run = run_config(24, 4)
    assert active.widest_stage(chosen, run, [0, 1, 2, 3, 5]) == 2
    assert active.widest_stage(chosen, run, [5]) == 1
    assert active.widest_stage(chosen, run, []) == 0


# -- the model of a round and its uncertainty --------------------------------------------------


def synthetic(n=60, f=30, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.random((n, f), dtype=np.float32)
    Y = np.stack(
        [
            (X[:, 0] > 0.5),
            (X[:, 1] + X[:, 2] > 1.0),
            np.ones(n, bool),  # one class: no boundary
        ],
        axis=1,
    ).astype(np.int8)
    return X, Y


def test_a_reselecting_round_fits_the_papers_model():
    X, Y = synthetic()
    config = LearningConfig(n_relevant=5)
    model = fit_round_model(X, Y, config=config, reselect=True)
    assert model.behaviours[2] is None and np.isnan(model.margin_scale[2])
    assert model.reselected.tolist() == [True, True, False] and model.trained_on == 60
    for b in (0, 1):
        expected = BehaviourClassifier(config).fit(X, Y[:, b])
        np.testing.assert_array_equal(model.behaviours[b].selected, expected.model_.selected)
        np.testing.assert_array_equal(model.behaviours[b].coef, expected.model_.coef)
        assert model.margin_scale[b] == np.median(np.abs(expected.decision_function(X)))


def test_a_refit_keeps_the_features_and_equals_the_pipeline_on_them():
    X, Y = synthetic()
    config = LearningConfig(n_relevant=5)
    first = fit_round_model(X[:30], Y[:30], config=config, reselect=True)
    kept = [None if m is None else m.selected for m in first.behaviours]
    later = fit_round_model(X, Y, config=config, reselect=False, kept=kept)
    assert not later.reselected.any()
    for b in (0, 1):
        np.testing.assert_array_equal(later.behaviours[b].selected, kept[b])
    # The same arithmetic as the pipeline with that selection: scaling per feature, then the SVM.
    from sklearn.preprocessing import MinMaxScaler

    from afford.learning.config import make_svm

    sel = kept[0]
    full = MinMaxScaler().fit(X.astype(np.float64))
    svm = make_svm(config).fit(full.transform(X.astype(np.float64))[:, sel], Y[:, 0])
    refit = refit_behaviour(X, Y[:, 0].astype(np.int64), sel, config)
    np.testing.assert_array_equal(refit.coef, svm.coef_.reshape(-1))
    np.testing.assert_array_equal(refit.scale, full.scale_[sel])


def test_a_behaviour_with_a_second_outcome_gets_its_features_at_once():
    X, Y = synthetic()
    Y[:, 2] = Y[:, 0]
    config = LearningConfig(n_relevant=5)
    first = fit_round_model(X[:30], np.ones((30, 3), np.int8), config=config, reselect=True)
    assert not first.scored and (first.uncertainty(X) == np.inf).all()
    later = fit_round_model(X, Y, config=config, reselect=False, kept=[None, None, None])
    assert later.reselected.all() and later.scored


def test_uncertainty_is_the_smallest_normalised_margin():
    def linear(weight: float, bias: float) -> BehaviourModel:
        return BehaviourModel(
            selected=np.array([0]),
            scale=np.ones(1),
            offset=np.zeros(1),
            coef=np.array([weight]),
            intercept=bias,
            relevance=np.zeros(0),
        )

    model = RoundModel(
        behaviours=(linear(1.0, -0.5), None, linear(10.0, -2.5)),
        margin_scale=np.array([0.5, np.nan, 4.0]),
        reselected=np.ones(3, bool),
        trained_on=10,
    )
    X = np.array([[0.5], [0.0], [0.25], [1.0]], np.float32)
    first = np.abs(X[:, 0] - 0.5) / 0.5
    third = np.abs(10 * X[:, 0].astype(np.float64) - 2.5) / 4.0
    np.testing.assert_allclose(model.uncertainty(X), np.minimum(first, third))
    assert model.uncertainty(X)[2] == 0.0  # on the third behaviour's boundary
