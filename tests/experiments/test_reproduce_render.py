"""``afford reproduce --render DIR``: a reproduction's index (README.md, results.json and, with
``--publish``, the page and its figures) rendered from its runs' results alone, running nothing.

The committed index re-renders byte for byte: README.md and results.json from
reproduction/runs/*/*/results.json and the call's record; docs/reproduction.md and its figures
from the same summary and each experiment's first-seed report as its render gives it (in the
fast tier from the committed seed-0 reports, which tests/experiments/test_render.py re-renders
byte for byte from their results; in the slow tier from results.json alone, end to end).
The other cases use the machinery's stand-in experiments (no physics).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import _fake_experiment
import pytest

from afford.cli import main
from afford.errors import InputError
from afford.experiments import registry
from afford.experiments.publish import ReportRender, publish_reproduction, render_page
from afford.experiments.reproduce import MARKER, render_reproduction, run_reproduce

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "reproduction"
DOCS = ROOT / "docs"
ONLY = ["fake-a", "fake-b"]


def copy_results(tmp_path: Path, *, data_files: bool = False) -> Path:
    """The committed reproduction's marker, summary, README and runs' results.json (and, with
    ``data_files``, what a render reads beside them) under ``tmp_path``; no report, no figure."""
    out = tmp_path / "reproduction"
    names = [MARKER, "results.json", "README.md"]
    for results in sorted(COMMITTED.glob("runs/seed-*/*/results.json")):
        names.append(results.relative_to(COMMITTED).as_posix())
        if data_files:
            kept = json.loads(results.read_text(encoding="utf-8")).get("data_files", [])
            names += [(results.parent / n).relative_to(COMMITTED).as_posix() for n in kept]
    for name in names:
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(COMMITTED / name, out / name)
    return out


def committed_docs(tmp_path: Path) -> Path:
    """A folder with the committed page and the manifest of its figures (not the figures)."""
    docs = tmp_path / "docs"
    (docs / "figures").mkdir(parents=True)
    shutil.copyfile(DOCS / "reproduction.md", docs / "reproduction.md")
    manifest = ".afford-reproduction.json"
    shutil.copyfile(DOCS / "figures" / manifest, docs / "figures" / manifest)
    return docs


def test_the_committed_readme_and_results_re_render_byte_for_byte(tmp_path, capsys):
    out = copy_results(tmp_path)
    assert main(["reproduce", "--render", str(out)]) == 0
    assert "rewritten from the runs' results.json" in capsys.readouterr().out
    for name in ("README.md", "results.json"):
        assert (out / name).read_bytes() == (COMMITTED / name).read_bytes(), name


def test_the_committed_page_re_renders_byte_for_byte_from_the_summary_and_reports():
    summary = json.loads((COMMITTED / "results.json").read_text(encoding="utf-8"))
    reports = {}
    for name, entry in summary["experiments"].items():
        folder = (COMMITTED / entry["reports"][0]).parent
        figures = json.loads((folder / "results.json").read_text(encoding="utf-8"))["figures"]
        reports[name] = ReportRender(
            markdown=(folder / "report.md").read_text(encoding="utf-8"),
            files={f: (folder / f).read_bytes() for f in figures},
        )
    page = render_page(summary, reports)
    assert page.pop("reproduction.md") == (DOCS / "reproduction.md").read_bytes()
    listed = json.loads((DOCS / "figures" / ".afford-reproduction.json").read_text())["files"]
    assert sorted(page) == [f"figures/{name}" for name in listed]
    for name, data in page.items():
        assert data == (DOCS / name).read_bytes(), name


@pytest.mark.slow
def test_the_committed_index_and_page_re_render_from_results_alone(tmp_path, capsys):
    out, docs = copy_results(tmp_path, data_files=True), committed_docs(tmp_path)
    assert main(["reproduce", "--render", str(out), "--publish", str(docs), "--json"]) == 0
    done = json.loads(capsys.readouterr().out)
    assert done["published"]["page"] == str(docs / "reproduction.md")
    for name in ("README.md", "results.json"):
        assert (out / name).read_bytes() == (COMMITTED / name).read_bytes(), name
    written = sorted(p.relative_to(docs).as_posix() for p in docs.rglob("*.png"))
    assert written == sorted(
        Path(f).relative_to(docs).as_posix() for f in done["published"]["figures"]
    )
    for name in ["reproduction.md", *written]:
        assert (docs / name).read_bytes() == (DOCS / name).read_bytes(), name
    assert not list(out.glob("runs/*/*/report.md"))  # the reports are not touched


@pytest.fixture
def fakes(monkeypatch):
    for name in ONLY:
        monkeypatch.setitem(
            registry.EXPERIMENTS,
            name,
            registry.Experiment(name=name, section="test", title=name, module="_fake_experiment"),
        )
    _fake_experiment.RUNS.clear()
    _fake_experiment.FAIL_ONCE.clear()
    return _fake_experiment


def snapshot(root: Path) -> dict[str, tuple[int, int]]:
    return {
        str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def test_a_render_runs_nothing_and_gives_what_the_run_wrote(fakes, tmp_path):
    out, docs = tmp_path / "repro", tmp_path / "docs"
    docs.mkdir()
    run_reproduce(scale="quick", seeds=[0, 1], out=out, only=ONLY)
    publish_reproduction(out, docs)
    before = {n: (out / n).read_bytes() for n in ("README.md", "results.json")}
    page = (docs / "reproduction.md").read_bytes()
    runs = dict(fakes.RUNS)
    done = render_reproduction(out, publish=docs)
    assert fakes.RUNS == runs  # nothing run; the record is the run's
    assert done["skipped"] == [] and "rendered_s" in done
    assert {n: (out / n).read_bytes() for n in before} == before
    assert (docs / "reproduction.md").read_bytes() == page
    # What it wrote is reproduce's: the next run replaces it without --overwrite.
    run_reproduce(scale="quick", seeds=[0, 1], out=out, only=ONLY)
    assert fakes.RUNS == runs


def test_a_render_takes_the_numbers_from_the_runs_results(fakes, tmp_path):
    out = tmp_path / "repro"
    run_reproduce(scale="quick", seeds=[0, 1], out=out, only=ONLY)
    recorded = json.loads((out / "results.json").read_text())
    results = out / "runs" / "seed-1" / "fake-b" / "results.json"
    stored = json.loads(results.read_text())
    stored["value"] = 0.9
    stored["headline"][0]["ours"] = 0.9
    results.write_text(json.dumps(stored, indent=2) + "\n")
    render_reproduction(out)
    readme = (out / "README.md").read_text()
    assert "| value | 60.0 % | 70.0 % ± 28 | 50.0 %, 90.0 % |" in readme
    assert "Across seeds: 0.50, 0.90\n" in readme  # across_seeds, from the runs too
    summary = json.loads((out / "results.json").read_text())
    assert summary["experiments"]["fake-b"]["headline"][0]["values"] == [0.5, 0.9]
    # The call's record stays the run's.
    assert {k: v for k, v in summary.items() if k != "experiments"} == {
        k: v for k, v in recorded.items() if k != "experiments"
    }


def test_an_edited_readme_is_not_replaced_by_a_render_without_overwrite(fakes, tmp_path, capsys):
    out = tmp_path / "repro"
    run_reproduce(scale="quick", seeds=[0], out=out, only=ONLY)
    with open(out / "README.md", "a", encoding="utf-8") as handle:
        handle.write("\nA note of mine.\n")
    before = snapshot(out)
    assert main(["reproduce", "--render", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --out: ") and "README.md: changed since" in err
    assert len(err.splitlines()) == 1 and snapshot(out) == before
    assert main(["reproduce", "--render", str(out), "--overwrite"]) == 0
    assert "A note of mine." not in (out / "README.md").read_text()
    assert main(["reproduce", "--render", str(out)]) == 0  # its own again


def test_an_edited_page_is_refused_before_the_index_is_written(fakes, tmp_path, capsys):
    out, docs = tmp_path / "repro", tmp_path / "docs"
    docs.mkdir()
    run_reproduce(scale="quick", seeds=[0], out=out, only=ONLY)
    publish_reproduction(out, docs)
    figure = docs / "figures" / "fake-a-figure.png"
    figure.write_text("a picture of mine")
    before, published = snapshot(out), snapshot(docs)
    assert main(["reproduce", "--render", str(out), "--publish", str(docs)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --publish: ") and "fake-a-figure.png: changed since" in err
    assert snapshot(out) == before and snapshot(docs) == published
    render_reproduction(out, publish=docs, overwrite=True)
    assert figure.read_text() == "not really a png"


@pytest.mark.parametrize(
    "extra, flag",
    [
        (["--seeds", "0"], "--seeds"),
        (["--scale", "quick"], "--scale"),
        (["--only", "fake-a"], "--only"),
        (["--finished-only"], "--finished-only"),
        (["--out", "elsewhere"], "--out"),
        (["--workers", "1"], "--workers"),
    ],
)
def test_a_render_refuses_the_options_of_a_run(fakes, tmp_path, capsys, extra, flag):
    out = tmp_path / "repro"
    run_reproduce(scale="quick", seeds=[0], out=out, only=ONLY)
    before = snapshot(tmp_path)
    assert main(["reproduce", "--render", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {flag}: cannot be given with --render"), err
    assert snapshot(tmp_path) == before


def test_a_render_refuses_what_is_not_a_reproduction_in_one_line(fakes, tmp_path, capsys):
    out = tmp_path / "repro"
    assert main(["reproduce", "--render", str(out)]) == 2
    assert "error: --render: " in capsys.readouterr().err
    run_reproduce(scale="quick", seeds=[0, 1], out=out, only=ONLY)
    # The page's folder must not be the reproduction's, nor lie inside it.
    (out / "docs").mkdir()
    for docs, says in (
        (out, "must differ from --render"),
        (out / "docs", "must not lie inside --render"),
    ):
        assert main(["reproduce", "--render", str(out), "--publish", str(docs)]) == 2
        assert capsys.readouterr().err.startswith(f"error: --publish: {says}")
    (out / "runs" / "seed-1" / "fake-a" / "results.json").unlink()
    assert main(["reproduce", "--render", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --render: ") and "seed-1/fake-a" in err
    assert len(err.splitlines()) == 1
    with pytest.raises(InputError, match="no readable results.json"):
        render_reproduction(out)


def test_a_first_report_that_does_not_render_is_refused_in_one_line(fakes, tmp_path, capsys):
    out, docs = tmp_path / "repro", tmp_path / "docs"
    docs.mkdir()
    run_reproduce(scale="quick", seeds=[0], out=out, only=ONLY)
    results = out / "runs" / "seed-0" / "fake-a" / "results.json"
    stored = json.loads(results.read_text())
    del stored["value"]  # as if an older afford wrote it, without what render reads
    results.write_text(json.dumps(stored))
    before = snapshot(tmp_path)
    assert main(["reproduce", "--render", str(out), "--publish", str(docs)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --out: ") and "does not render from its results" in err
    assert len(err.splitlines()) == 1 and snapshot(tmp_path) == before
