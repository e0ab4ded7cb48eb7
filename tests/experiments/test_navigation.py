"""``navigation`` (5.5) end to end at quick scale: every controller in the same rooms, the
numbers of the report in results.json, the figures, and a cached run reused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from _report_numbers import missing_numbers

from afford.cli import main
from afford.experiments.navigation import CONTROLLERS, METRICS, SIZES
from afford.experiments.navigation_report import DRAWN_FILE
from afford.experiments.runner import render_report, run_experiment

RUNS = Path(__file__).resolve().parents[2] / "reproduction" / "runs"


def test_navigation_quick_end_to_end(tmp_path, experiment_cache):
    results = run_experiment(
        "navigation", scale="quick", seed=0, out=tmp_path, data_dir=experiment_cache, workers=2
    )
    folder = tmp_path / "navigation"
    saved = json.loads((folder / "results.json").read_text())
    assert saved["experiment"] == "navigation" and saved["scale"] == "quick"
    rooms, steps = SIZES["quick"].rooms, SIZES["quick"].steps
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
    # The figures' runs lie beside the results, and the report comes back from the two alone.
    assert saved["data_files"] == [DRAWN_FILE] and (folder / DRAWN_FILE).is_file()
    rendered = tmp_path / "rendered" / "navigation"
    rendered.mkdir(parents=True)
    for name in ("results.json", DRAWN_FILE):
        shutil.copy(folder / name, rendered / name)
    done = render_report(rendered)
    assert done["figures"] == saved["figures"]
    for name in ["report.md", *saved["figures"]]:
        assert (rendered / name).read_bytes() == (folder / name).read_bytes(), name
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


def test_render_without_the_drawn_runs_is_refused_in_one_line(tmp_path, capsys):
    folder = tmp_path / "navigation"
    folder.mkdir()
    shutil.copy(RUNS / "seed-0" / "navigation" / "results.json", folder / "results.json")
    assert main(["experiment", "navigation", "--render", str(folder)]) == 2
    err = capsys.readouterr().err
    assert DRAWN_FILE in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in folder.iterdir()) == ["results.json"]
