"""Reports re-render from their results alone (``afford experiment NAME --render DIR``): every
committed report in reproduction/runs/ comes back byte for byte, its figures too (or, where the
CPU differs from the one that drew them, but for a few anti-aliased pixels: ``same_picture``);
a module without ``render`` is refused in one line."""

from __future__ import annotations

import json
import shutil
import sys
import types
from pathlib import Path

import _fake_experiment
import pytest

from afford.cli import main
from afford.experiments.registry import EXPERIMENTS, Experiment
from afford.experiments.runner import render_report

RUNS = Path(__file__).resolve().parents[2] / "reproduction" / "runs"


#: The committed report folders (every registered experiment renders from its results).
REPORTS = sorted(
    p for p in RUNS.glob("seed-*/*") if p.name in EXPERIMENTS and (p / "report.md").exists()
)
#: Seed 0's reports in the fast tier; the other seeds' (the same code, other numbers) slow.
CASES = [
    pytest.param(p, marks=() if p.parent.name == "seed-0" else pytest.mark.slow) for p in REPORTS
]


def test_the_committed_reports_cover_the_experiments():
    # rooms has no committed report yet.
    assert {p.name for p in REPORTS} == set(EXPERIMENTS) - {"rooms"}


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
    # The runner records render's figures in results.json: the same list, in the same order.
    assert done["figures"] == json.loads((report / "results.json").read_text())["figures"]
    written = sorted(p.name for p in folder.iterdir())
    assert written == sorted(["results.json", "report.md", *data_files, *done["figures"]])
    assert (folder / "report.md").read_bytes() == (report / "report.md").read_bytes()
    for name in done["figures"]:
        assert same_picture(folder / name, report / name), name


def same_picture(made: Path, committed: Path) -> bool:
    """Byte for byte, or the same picture but for a few anti-aliased pixels.

    matplotlib's transforms run through NumPy, whose SIMD kernels differ in the last bit between
    CPUs (seed 2's Figure 18, drawn on one AMD EPYC, comes back with one pixel of 478,192
    changed on another); that moves an edge's anti-aliasing, never a line, a mark or a label.
    """
    if made.read_bytes() == committed.read_bytes():
        return True
    import numpy as np
    from PIL import Image

    a = np.asarray(Image.open(made).convert("RGBA"), dtype=np.int16)
    b = np.asarray(Image.open(committed).convert("RGBA"), dtype=np.int16)
    if a.shape != b.shape:
        return False
    changed = np.any(a != b, axis=-1)
    return bool(changed.sum() <= max(4, changed.size // 10_000))


def test_a_module_without_render_is_refused_in_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(
        EXPERIMENTS,
        "fake-a",
        Experiment(name="fake-a", section="test", title="fake-a", module="_fake_experiment"),
    )
    assert main(["experiment", "fake-a", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    # The same stand-in without render: neither run (before any work) nor re-rendered.
    bare = types.ModuleType("_fake_without_render")
    bare.SIZES, bare.run = _fake_experiment.SIZES, _fake_experiment.run
    monkeypatch.setitem(sys.modules, bare.__name__, bare)
    without = Experiment(name="fake-a", section="test", title="fake-a", module=bare.__name__)
    monkeypatch.setitem(EXPERIMENTS, "fake-a", without)
    for argv in (
        ["experiment", "fake-a", "--out", str(tmp_path / "new")],
        ["experiment", "fake-a", "--render", str(tmp_path / "fake-a")],
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "has no render" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "new").exists()


def test_render_refuses_another_experiments_or_missing_results_in_one_line(tmp_path, capsys):
    ramps = tmp_path / "ramps"
    shutil.copytree(RUNS / "seed-0" / "ramps", ramps)
    assert main(["experiment", "gaps", "--render", str(ramps)]) == 2
    assert "not gaps's" in capsys.readouterr().err
    assert main(["experiment", "ramps", "--render", str(tmp_path / "nothing")]) == 2
    assert "no readable results.json" in capsys.readouterr().err
