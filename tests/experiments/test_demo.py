"""The demo runs the whole loop at tiny scale and writes its report."""

from __future__ import annotations

import json

import numpy as np

from afford.cli import main
from afford.experiments.figures import relevance_maps
from afford.learning import load_model


def test_demo_end_to_end(tmp_path, capsys):
    out = tmp_path / "demo"
    argv = [
        "demo",
        "--out",
        str(out),
        "--train-episodes",
        "24",
        "--test-episodes",
        "6",
        "--scenes",
        "1",
        "--workers",
        "1",
        "--json",
    ]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["train"]["done"] == 24 and report["heldout"]["done"] == 6
    assert len(report["learn"]["behaviours"]) == 7
    assert 0.0 <= report["evaluate"]["mean"]["accuracy"] <= 1.0
    for name in (
        "README.md",
        "summary.json",
        "model.npz",
        "accuracy_cv.png",
        "accuracy_heldout.png",
        "relevance.png",
        "scene00_predicted.png",
        "scene00_outcomes.png",
    ):
        assert (out / name).is_file(), name
    text = (out / "README.md").read_text()
    assert "held-out" in text and "relevance.png" in text
    # The new scene's prediction is compared with what the physics then gave.
    scene = report["scenes"][0]
    assert len(scene["predicted"]) == len(scene["actual"]) == 7
    assert scene["agree"] == sum(
        p == a for p, a in zip(scene["predicted"], scene["actual"], strict=True)
    )
    # Relevance maps: one per behaviour, scaled to a peak of 1 where any feature is selected.
    maps = relevance_maps(load_model(out / "model.npz"))
    assert maps.shape == (7, 360, 360)
    assert np.all((maps >= 0) & (maps <= 1))
    # An existing report is never replaced silently.
    assert main(argv) == 2
    assert "exists" in capsys.readouterr().err


def test_demo_refuses_bad_sizes(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path / "d"), "--train-episodes", "3"]) == 2
    assert "--train-episodes" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()
