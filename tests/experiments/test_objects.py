"""``objects`` (5.4.1, Table 3) end to end at quick scale, its values checked against the
physics' outcomes it cached, and its pieces: the 15 cases, the single-object scenes, the rules
of the paper's observations."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.experiments.objects import (
    LATERAL_BANDS_M,
    SIZES,
    TYPES,
    X_RANGE_M,
    Y_RANGE_M,
    cases,
    observations,
    single_object_scenes,
)
from afford.experiments.paper import TABLE3_ACCURACY
from afford.experiments.runner import run_experiment
from afford.sim.episode import run_episode


@pytest.fixture(scope="module")
def saved(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("objects")
    run_experiment("objects", scale="quick", seed=0, out=out, data_dir=experiment_cache, workers=2)
    folder = out / "objects"
    return folder, json.loads((folder / "results.json").read_text())


def test_cases_are_the_papers_order():
    subsets = cases()
    assert len(subsets) == 15 and len(set(subsets)) == 15
    assert subsets[:4] == [("lying_cylinder",), ("box",), ("cylinder",), ("sphere",)]
    assert subsets[8] == ("box", "sphere") and subsets[14] == TYPES
    # The paper's text: lying cylinders are in training in cases 1, 5, 6, 7, 11, 12, 13, 15.
    with_lying = [n for n, s in enumerate(subsets, 1) if "lying_cylinder" in s]
    assert with_lying == [1, 5, 6, 7, 11, 12, 13, 15]


@pytest.mark.parametrize("kind", TYPES)
def test_single_object_scenes_hold_one_object_of_the_kind_in_front(kind):
    scenes = single_object_scenes(3, f"test-{kind}", kind, 12)
    assert len(scenes) == 12
    for scene in scenes:
        (obj,) = scene.objects
        assert obj.kind == ("cylinder" if "cylinder" in kind else kind)
        assert (kind == "lying_cylinder") == bool(getattr(obj, "lying", False))
        assert X_RANGE_M[0] <= obj.center[0] <= X_RANGE_M[1]
        assert Y_RANGE_M[0] <= obj.center[1] <= Y_RANGE_M[1]
    again = single_object_scenes(3, f"test-{kind}", kind, 12)
    assert [s.to_json() for s in again] == [s.to_json() for s in scenes]
    assert single_object_scenes(4, f"test-{kind}", kind, 1)[0].to_json() != scenes[0].to_json()


def test_every_observation_holds_on_the_papers_table_and_the_rules_can_fail():
    paper = np.asarray(TABLE3_ACCURACY)
    assert all(o["holds"] for o in observations(paper, all_traversable=(4,)))
    # Boxes-only training that predicts spheres well, and lying cylinders that carry nothing.
    spoiled = paper.copy()
    spoiled[1, 3] = 0.9
    spoiled[[0, 4, 5, 6, 10, 11, 12], :] = 0.5
    held = {o["name"]: o["holds"] for o in observations(spoiled, all_traversable=(4,))}
    assert held == {
        "only-traversable": True,
        "position-decides": False,
        "lying-alone-generalises": False,
        "lying-carries": False,
        "both-outcomes": True,
    }
    assert not observations(paper, all_traversable=())[0]["holds"]


def test_table3_quick_end_to_end(saved):
    folder, results = saved
    sizes = SIZES["quick"].sizes()
    rows = results["table3"]
    assert len(rows) == 60
    assert {(r["case"], r["test_type"]) for r in rows} == {
        (c, t) for c in range(1, 16) for t in TYPES
    }
    for r in rows:
        assert r["train_types"] == list(cases()[r["case"] - 1])
        assert 0.0 <= r["accuracy"] <= 1.0
        assert r["paper"] == TABLE3_ACCURACY[r["case"] - 1][TYPES.index(r["test_type"])]
    for c in results["cases"]:
        assert c["n_train"] == sizes["train_episodes"]
    shares = results["test_traversable_share"]
    # Cases whose training episodes all went forward (read from the physics' outcomes): the
    # model is constant, every test scene is predicted traversable, so the accuracy on each
    # type is its traversable share.
    constant = [c["case"] for c in results["cases"] if c["train_traversable"] == 1.0]
    assert constant == results["all_traversable_cases"]
    assert all(c["constant"] == (c["case"] in constant) for c in results["cases"])
    for r in rows:
        if r["case"] in constant:
            assert r["predicted_traversable"] == 1.0
            assert r["accuracy"] == pytest.approx(shares[r["test_type"]])
    # Spheres always roll aside here: sphere-only training (case 4) is one such case.
    if results["cases"][3]["train_traversable"] == 1.0:
        assert 4 in constant
    # Each cell's errors are at least the gap between its predicted and actual shares.
    for r in rows:
        share, pred = shares[r["test_type"]], r["predicted_traversable"]
        assert abs(pred - share) <= 1.0 - r["accuracy"] + 1e-9
    ours = results["observations"]["ours"]
    assert [o["name"] for o in ours] == [o["name"] for o in results["observations"]["paper"]]
    assert all(o["holds"] for o in results["observations"]["paper"])
    # Case 15's errors by lateral band: every test episode in one band, the errors those of
    # its Table 3 cell, the shares those of the pool.
    n_test = sizes["test_per_type"]
    for kind, bands in results["lateral_errors"].items():
        assert [(b["from_m"], b["to_m"]) for b in bands] == [
            (low, None if high == float("inf") else high) for low, high in LATERAL_BANDS_M
        ]
        assert sum(b["n"] for b in bands) == n_test
        cell = next(r for r in rows if r["case"] == 15 and r["test_type"] == kind)
        assert sum(b["errors"] for b in bands) == round((1 - cell["accuracy"]) * n_test)
        assert all(b["errors"] == b["false_afforded"] + b["false_not_afforded"] for b in bands)
        traversable = sum(b["traversable_share"] * b["n"] for b in bands if b["n"])
        assert traversable == pytest.approx(shares[kind] * n_test)
    assert "## Where the errors lie" in (folder / "report.md").read_text()
    headline = results["headline"]
    assert len(headline) == 62 and headline[0]["paper"] == 0.96
    assert (folder / "table3.png").stat().st_size > 10_000
    report = (folder / "report.md").read_text()
    assert missing_numbers(report, results) == []


def test_the_test_pools_outcomes_are_the_physics(saved, experiment_cache):
    """The first test scenes of each type rerun under physics give the pool's outcomes: the
    pool's traversable share is a count of these (re-simulated here for a few)."""
    _, results = saved
    from afford.experiments.context import ExperimentContext
    from afford.experiments.objects import GO_FORWARD

    ctx = ExperimentContext(
        name="objects",
        scale="quick",
        seed=0,
        folder=experiment_cache,
        data_dir=experiment_cache,
        sizes=SIZES["quick"].sizes(),
        workers=1,
    )
    n = SIZES["quick"].test_per_type
    for kind in ("box", "sphere"):
        scenes = single_object_scenes(0, f"objects-test-{kind}", kind, n)
        cached = ctx.sweep(f"objects-test-{kind}-0", scenes, behaviours=(GO_FORWARD,))
        assert cached.success[:, GO_FORWARD].mean() == pytest.approx(
            results["test_traversable_share"][kind]
        )
        for k in (0, 1):
            fresh = run_episode(scenes[k], seed=0, behaviours=(GO_FORWARD,))
            assert bool(fresh.success[GO_FORWARD]) == bool(cached.success[k, GO_FORWARD])
