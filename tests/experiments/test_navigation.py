"""``navigation`` (5.5) end to end at quick scale: every controller in the same rooms, the
numbers of the report in results.json, the figures, and a cached run reused."""

from __future__ import annotations

import json

from _report_numbers import missing_numbers

from afford.experiments.navigation import CONTROLLERS, METRICS, SIZES
from afford.experiments.runner import run_experiment


def test_navigation_quick_end_to_end(tmp_path, experiment_cache):
    results = run_experiment(
        "navigation", scale="quick", seed=0, out=tmp_path, data_dir=experiment_cache, workers=2
    )
    folder = tmp_path / "navigation"
    saved = json.loads((folder / "results.json").read_text())
    assert saved["experiment"] == "navigation" and saved["scale"] == "quick"
    rooms, steps = SIZES["quick"]["rooms"], SIZES["quick"]["steps"]
    controllers = saved["controllers"]
    assert list(controllers) == list(CONTROLLERS)
    for name, entry in controllers.items():
        runs = entry["runs"]
        assert len(runs) == rooms and all(r["controller"] == name for r in runs)
        assert sorted(r["room"] for r in runs) == list(range(rooms))
        for run in runs:
            assert run["steps"] == steps or run["terminated"]
            assert run["collisions"] <= run["steps"]
            assert run["area_covered_m2"] >= 0.0
        for key, _, _ in METRICS:
            assert entry["per_room"][key]["n"] in (0, rooms)
    # The oracle acts on the physics' truth: its behaviours do not fail.
    oracle = controllers["oracle"]["runs"]
    assert sum(r["wrong_predictions_acted_on"] for r in oracle) == 0
    assert controllers["random"]["per_room"]["wrong_predictions_acted_on"]["mean"] is None
    for picture in ("aggressive.png", "cautious.png"):
        assert (folder / picture).stat().st_size > 10_000
    report = (folder / "report.md").read_text()
    assert missing_numbers(report, saved) == []
    assert results["headline"][0]["name"] == "aggressive: distance"
    # Every run is cached on its own: a second report reuses them all (and is identical).
    again = run_experiment(
        "navigation",
        scale="quick",
        seed=0,
        out=tmp_path / "again",
        data_dir=experiment_cache,
        workers=1,
    )
    assert again["controllers"] == saved["controllers"]
