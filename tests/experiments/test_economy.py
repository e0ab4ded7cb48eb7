"""``economy`` (5.3, Figure 8, Table 4, 5.3.2): the pieces on hand-made data, then end to end at
quick scale on the shared clutter dataset with its values checked."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.errors import InputError
from afford.experiments.economy import (
    SIZES,
    accuracy_curve,
    category_shares,
    n_grid,
    smallest_within,
    top_features,
)
from afford.experiments.economy_plot import band_shares, cell_relevance, fine_relevance
from afford.experiments.runner import run_experiment
from afford.learning import LearningConfig
from afford.perception.layout import GROUPS, FeatureConfig, feature_index, feature_info
from afford.perception.layout import feature_name as layout_name

PAPER = FeatureConfig()


def test_n_grid_doubles_then_takes_every_feature():
    assert n_grid(3900) == [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 3900]
    assert n_grid(8) == [1, 2, 4, 8]
    assert list(SIZES["quick"].n_grid) == n_grid(3900) == list(SIZES["paper"].n_grid)
    # The clutter experiment's sizes, so that its dataset and model are shared.
    assert SIZES["quick"].episodes == 200 and SIZES["paper"].episodes == 5000


def _rows(accuracies: dict[int, float]) -> list[dict]:
    return [{"behaviour": "b", "n": n, "accuracy": a} for n, a in accuracies.items()]


def test_smallest_within_one_point():
    rows = _rows({1: 0.70, 2: 0.845, 4: 0.851, 8: 0.86, 16: 0.855})
    (got,) = smallest_within(rows, ["b"], vector_length=16)
    # 0.851 is 0.9 points below the best (0.86); 0.845 is 1.5 below.
    assert got == {
        "behaviour": "b",
        "n": 4,
        "accuracy": 0.851,
        "best_n": 8,
        "best_accuracy": 0.86,
        "share": 4 / 16,
    }
    # Exactly one point below counts as within; ties for the best go to the fewer features.
    (edge,) = smallest_within(_rows({1: 0.80, 2: 0.81, 4: 0.81}), ["b"], vector_length=4)
    assert (edge["n"], edge["best_n"]) == (1, 2)
    empty = smallest_within([{"behaviour": "b", "n": 1, "accuracy": None}], ["b"], vector_length=1)
    assert empty[0]["n"] is None and empty[0]["share"] is None


def test_accuracy_curve_equals_a_pipeline_refitted_per_n():
    """ReliefF once per fold serving every n gives what refitting the pipeline per n gives."""
    from sklearn.model_selection import cross_val_score

    from afford.learning.pipeline import behaviour_pipeline
    from afford.learning.search import stratified_folds

    rng = np.random.default_rng(3)
    X = rng.random((60, 12))
    Y = np.column_stack([(X[:, 2] + 0.3 * X[:, 7] > 0.7), (X[:, 5] < 0.4)]).astype(np.int64)
    config = LearningConfig(n_relevant=4, C=10.0, n_iterations="all")
    rows = accuracy_curve(X, Y, config=config, n_values=[1, 4, 12], cv=3, names=["a", "b"])
    assert [(r["behaviour"], r["n"]) for r in rows] == [
        (name, n) for name in ("a", "b") for n in (1, 4, 12)
    ]
    for r in rows:
        b = "ab".index(r["behaviour"])
        pipe = behaviour_pipeline(LearningConfig(n_relevant=r["n"], C=10.0, n_iterations="all"))
        folds = stratified_folds(Y[:, b], 3, config.random_state)
        plain = cross_val_score(pipe, X, Y[:, b], cv=folds, scoring="accuracy")
        assert r["accuracy"] == pytest.approx(plain.mean(), abs=1e-12)
    # A behaviour with one outcome only has no scores (every n still listed).
    Y[:, 1] = 1
    rows = accuracy_curve(X, Y, config=config, n_values=[1, 4], cv=3, names=["a", "b"])
    assert [r["accuracy"] for r in rows if r["behaviour"] == "b"] == [None, None]


def test_top_features_and_shares_follow_the_layout():
    relevance = np.zeros((2, PAPER.vector_length))
    planted = [
        feature_index(layer=0, row=2, col=2, group="distance", stat="min"),
        feature_index(layer=3, row=1, col=4, group="theta", bin=9),
        feature_index(layer=1, row=0, col=0, group="phi", bin=0),
        feature_index(layer=2, row=4, col=1, group="distance", stat="mean"),
    ]
    relevance[0, planted] = [0.4, 0.3, 0.2, 0.1]
    rows = top_features(relevance, ["a", "b"], PAPER, top=4)
    # Behaviour "b" has no weights (one outcome only): no ranking.
    assert [r["index"] for r in rows] == planted and {r["behaviour"] for r in rows} == {"a"}
    for r in rows:
        info = feature_info(r["index"], PAPER)
        assert r["name"] == layout_name(r["index"], PAPER) == info.name
        assert r["type"] == info.group and (r["layer"], r["row"], r["col"]) == (
            info.layer,
            info.row,
            info.col,
        )
        assert r["name"].startswith(r["cell"] + " ")
    assert rows[1]["lo_deg"] == 0.0 and rows[1]["hi_deg"] == 20.0 and rows[0]["lo_deg"] is None
    shares = category_shares(relevance, ["a", "b"], PAPER, tops=(2, 4))
    assert shares == [
        {"behaviour": "a", "top": 2, "distance": 0.5, "theta": 0.5, "phi": 0.0},
        {"behaviour": "a", "top": 4, "distance": 0.5, "theta": 0.25, "phi": 0.25},
    ]


def test_cell_relevance_on_the_fine_grid():
    relevance = np.zeros((2, PAPER.vector_length))
    centre = feature_index(layer=0, row=2, col=2, group="distance", stat="min")
    shifted = feature_index(layer=3, row=4, col=4, group="phi", bin=3)  # clipped corner cell
    unused = feature_index(layer=0, row=0, col=0, group="distance", stat="max")
    relevance[0, [centre, shifted, unused]] = [0.6, 0.2, 0.9]
    relevance[1, centre] = -0.5  # negative weights count as 0
    cells = cell_relevance(relevance, [np.array([centre, shifted]), np.array([centre])], PAPER)
    assert cells.shape == (2, 100) and cells[0].sum() == pytest.approx(0.8)
    assert cells[0, 12] == pytest.approx(0.6) and cells[0, 99] == pytest.approx(0.2)
    assert not cells[1].any()
    fine = fine_relevance(cells, PAPER)
    assert fine.shape == (2, 10, 10) and fine[0].sum() == pytest.approx(0.8)
    assert np.allclose(fine[0, 4:6, 4:6], 0.15)  # the centre cell: four half-cells
    assert fine[0, 9, 9] == pytest.approx(0.2)  # the clipped corner: one half-cell
    bands = band_shares(fine, PAPER)
    assert bands["columns"][0] == pytest.approx([0, 0, 0.75, 0, 0.25])
    assert bands["rows"][0].sum() == pytest.approx(1.0) and not bands["columns"][1].any()


def test_bad_grid_is_refused(tmp_path, experiment_cache, monkeypatch):
    from afford.experiments import economy

    sizes = dataclasses.replace(SIZES["quick"], n_grid=(1, 2, 4))
    monkeypatch.setitem(economy.SIZES, "quick", sizes)
    with pytest.raises(InputError, match="n_grid"):
        run_experiment(
            "economy", scale="quick", seed=0, out=tmp_path, data_dir=experiment_cache, workers=2
        )


def test_economy_quick_end_to_end(tmp_path, experiment_cache):
    from afford.io.models import read_model

    run_experiment(
        "economy", scale="quick", seed=0, out=tmp_path, data_dir=experiment_cache, workers=2
    )
    folder = tmp_path / "economy"
    saved = json.loads((folder / "results.json").read_text())
    assert saved["experiment"] == "economy" and saved["scale"] == "quick"
    names, grid = saved["behaviours"], SIZES["quick"].n_grid
    assert len(names) == 7 and saved["go_forward"] == "turn+0"
    curve = saved["accuracy_vs_n"]
    # Every n for every behaviour, in order, each accuracy a fraction.
    assert [(r["behaviour"], r["n"]) for r in curve] == [(b, n) for b in names for n in grid]
    assert all(0.0 <= r["accuracy"] <= 1.0 for r in curve)
    # At the model's n the curve is the clutter experiment's cross-validated accuracy.
    n_model = SIZES["quick"].n_relevant
    assert [r["n"] for r in saved["at_model_n"]] == [n_model] * 7
    for row, at in zip(saved["clutter_accuracy"], saved["at_model_n"], strict=True):
        assert at["behaviour"] == row["name"]
        assert at["accuracy"] == pytest.approx(row["accuracy"], abs=1e-12)
    for pick in saved["smallest_n_within_1pt"]:
        mine = [r for r in curve if r["behaviour"] == pick["behaviour"]]
        best = max(r["accuracy"] for r in mine)
        within = [r["n"] for r in mine if r["accuracy"] >= best - 0.01 - 1e-12]
        assert pick["n"] == min(within) and pick["best_accuracy"] == best
        assert pick["share"] == pick["n"] / 3900
    model = read_model(experiment_cache / "models" / saved["model"]).model
    relevance = model.relevance_
    top20 = saved["top20"]
    for b, name in enumerate(names):
        rows = [r for r in top20 if r["behaviour"] == name]
        assert [r["rank"] for r in rows] == list(range(1, 21))
        ranking = np.argsort(-relevance[b], kind="stable")[:20]
        assert [r["index"] for r in rows] == ranking.tolist()
        for r in rows:
            info = feature_info(r["index"])
            assert r["name"] == layout_name(r["index"]) and r["type"] == info.group
            assert r["cell"] == f"L{info.layer} r{info.row}c{info.col}"
        # The top-20 shares are the types of those 20 rows.
        (share,) = [
            s for s in saved["category_shares"] if s["behaviour"] == name and s["top"] == 20
        ]
        for group in GROUPS:
            assert share[group] == sum(r["type"] == group for r in rows) / 20
    for share in saved["category_shares"]:
        assert sum(share[g] for g in GROUPS) == pytest.approx(1.0)
    assert {s["top"] for s in saved["category_shares"]} == {20, 320}
    for band in saved["bands"]:
        assert sum(band["columns"]) == pytest.approx(1.0) and sum(band["rows"]) == pytest.approx(1)
    assert len(saved["cell_relevance"]) == 7 * 100
    economy = saved["economy"]
    assert economy["agree"] is True
    assert economy["features_used"] == model.union_features_.size < 3900
    assert economy["features_all"] == 3900 and economy["images"] == SIZES["quick"].timing_images
    assert economy["selected_ms"] > 0 and economy["all_ms"] > 0
    assert len(economy["selected_ms_runs"]) == SIZES["quick"].timing_repeats
    assert saved["paper"]["top20_shares_go_forward"] == {
        "distance": 0.65,
        "theta": 0.3,
        "phi": 0.05,
    }
    report = (folder / "report.md").read_text()
    assert "give `clutter`'s accuracy: yes, for every behaviour" in report
    assert missing_numbers(report, saved) == []
    for picture in ("accuracy_vs_n.png", "relevance.png"):
        assert (folder / picture).stat().st_size > 10_000
    # The curve is memoised per behaviour: a second report reuses it (same numbers); one
    # behaviour's memo removed is computed again in this process (workers=1), and equals the
    # one computed in a worker process.
    memos = sorted((experiment_cache / "memo").glob("economy-curve-*.json"))
    assert len(memos) == 7
    memos[0].unlink()
    again = run_experiment(
        "economy",
        scale="quick",
        seed=0,
        out=tmp_path / "again",
        data_dir=experiment_cache,
        workers=1,
    )
    assert again["accuracy_vs_n"] == curve and again["top20"] == top20
