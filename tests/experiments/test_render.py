"""Reports re-render from their results alone (``afford experiment NAME --render DIR``): every
committed report in reproduction/runs/ of an experiment with a ``render`` comes back byte for
byte, figures included; the others are refused in one line."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from afford.cli import main
from afford.experiments.registry import EXPERIMENTS, Experiment
from afford.experiments.runner import render_report

RUNS = Path(__file__).resolve().parents[2] / "reproduction" / "runs"


def _rendering() -> list[Path]:
    """The committed report folders whose experiment renders from its results."""
    names = {name for name, e in EXPERIMENTS.items() if hasattr(e.load(), "render")}
    return sorted(
        p for p in RUNS.glob("seed-*/*") if p.name in names and (p / "report.md").exists()
    )


REPORTS = _rendering()
#: Seed 0's reports in the fast tier; the other seeds' (the same code, other numbers) slow.
CASES = [
    pytest.param(p, marks=() if p.parent.name == "seed-0" else pytest.mark.slow) for p in REPORTS
]


def test_the_migrated_experiments_have_committed_reports():
    assert {p.name for p in REPORTS} >= {"ramps", "gaps", "furniture", "clutter"}


@pytest.mark.parametrize("report", CASES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_a_committed_report_re_renders_byte_for_byte(report, tmp_path):
    folder = tmp_path / report.name
    folder.mkdir()
    shutil.copy(report / "results.json", folder / "results.json")
    # Data too large for results.json that render reads beside it (navigation's drawn runs).
    data_files = json.loads((report / "results.json").read_text()).get("data_files", [])
    for name in data_files:
        shutil.copy(report / name, folder / name)
    done = render_report(folder)
    written = sorted(p.name for p in folder.iterdir())
    assert written == sorted(["results.json", "report.md", *data_files, *done["figures"]])
    for name in ["report.md", *done["figures"]]:
        assert (folder / name).read_bytes() == (report / name).read_bytes(), name


def test_render_refuses_what_it_cannot_render_in_one_line(tmp_path, capsys, monkeypatch):
    # Every registered experiment renders now, so a registered stand-in without render (its
    # report written while it runs, no physics) is the one refused.
    fake = Experiment(name="fake-a", section="test", title="fake-a", module="_fake_experiment")
    monkeypatch.setitem(EXPERIMENTS, "fake-a", fake)
    assert main(["experiment", "fake-a", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main(["experiment", "fake-a", "--render", str(tmp_path / "fake-a")]) == 2
    err = capsys.readouterr().err
    assert "--render" in err and "rerun it" in err and len(err.strip().splitlines()) == 1
    ramps = tmp_path / "ramps"
    shutil.copytree(RUNS / "seed-0" / "ramps", ramps)
    assert main(["experiment", "gaps", "--render", str(ramps)]) == 2
    assert "not gaps's" in capsys.readouterr().err
    assert main(["experiment", "ramps", "--render", str(tmp_path / "nothing")]) == 2
    assert "no readable results.json" in capsys.readouterr().err
