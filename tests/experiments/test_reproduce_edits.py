"""``afford reproduce`` over a folder the user edited (issue 27, cause H): a file it did not write,
or one changed since it wrote it (its checksums in the marker), is the user's and is never
replaced without ``--overwrite``; the refusal comes before any work. ``--publish`` likewise.

The experiments are the machinery's stand-ins (no physics).
"""

from __future__ import annotations

import json

import _fake_experiment
import pytest

from afford.cli import main
from afford.errors import InputError
from afford.experiments import registry
from afford.experiments import reproduce as reproduce_module
from afford.experiments.publish import publish_reproduction
from afford.experiments.reproduce import MARKER, run_reproduce
from afford.experiments.written import Written

ONLY = ["fake-a", "fake-b"]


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


def snapshot(root):
    return {
        str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def reproduced(tmp_path, **kwargs):
    out = tmp_path / "repro"
    run_reproduce(scale="quick", seeds=[0, 1], out=out, only=ONLY, **kwargs)
    return out


def test_the_marker_holds_the_checksum_of_every_file_reproduce_wrote(fakes, tmp_path):
    out = reproduced(tmp_path)
    files = json.loads((out / MARKER).read_text())["files"]
    assert {"README.md", "results.json", "runs/seed-1/fake-b/report.md"} <= set(files)
    assert all(len(digests) == 1 for digests in files.values())
    assert not any(name.startswith("data/") for name in files)  # the cache is not a report


@pytest.mark.parametrize("edited", ["README.md", "results.json"])
def test_an_edited_readme_or_results_is_never_replaced_without_overwrite(
    fakes, tmp_path, edited, capsys
):
    out = reproduced(tmp_path)
    with open(out / edited, "a", encoding="utf-8") as handle:
        handle.write("\nA note of mine.\n")
    before = snapshot(out)
    runs = dict(fakes.RUNS)
    with pytest.raises(InputError, match=f"{edited}: changed since afford reproduce"):
        reproduced(tmp_path)
    argv = ["reproduce", "--out", str(out), "--seeds", "0,1", "--only", ",".join(ONLY)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --out: ") and "--overwrite" in err and len(err.splitlines()) == 1
    assert snapshot(out) == before and fakes.RUNS == runs  # nothing written, nothing run
    assert main([*argv, "--overwrite"]) == 0
    assert "A note of mine." not in (out / edited).read_text()
    assert main(argv) == 0  # what it wrote is its own again


def test_a_file_of_the_users_beside_the_reproduction_is_left_alone(fakes, tmp_path):
    out = reproduced(tmp_path)
    (out / "notes.md").write_text("mine")
    reproduced(tmp_path)
    assert (out / "notes.md").read_text() == "mine"


def test_an_edited_report_that_would_be_rerun_is_refused_before_any_run(
    fakes, tmp_path, monkeypatch
):
    out = reproduced(tmp_path)
    report = out / "runs" / "seed-0" / "fake-a" / "report.md"
    report.write_text(report.read_text() + "\nMy reading of it.\n")
    reproduced(tmp_path)  # finished reports are not rerun: the edit stays, nothing refused
    assert "My reading of it." in report.read_text()
    # Another afford version: every report is rerun, so the edited one would be replaced.
    newer = {**reproduce_module.versions(), "afford": "99.0"}
    monkeypatch.setattr(reproduce_module, "versions", lambda: newer)
    runs = dict(fakes.RUNS)
    with pytest.raises(InputError, match="seed-0/fake-a/report.md: changed since"):
        reproduced(tmp_path)
    assert fakes.RUNS == runs and "My reading of it." in report.read_text()
    reproduced(tmp_path, overwrite=True)
    assert "My reading of it." not in report.read_text()
    assert fakes.RUNS == {"fake-a": 4, "fake-b": 4}


def test_a_folder_of_an_older_afford_is_trusted_only_where_its_readme_is_its_results(
    fakes, tmp_path
):
    out = reproduced(tmp_path)
    # The marker as afford wrote it before checksums.
    (out / MARKER).write_text(json.dumps({"format": "afford-reproduce", "scale": "quick"}))
    reproduced(tmp_path)  # the README is what its results give: reproduce's, replaced
    assert "files" in json.loads((out / MARKER).read_text())
    (out / MARKER).write_text(json.dumps({"format": "afford-reproduce", "scale": "quick"}))
    (out / "README.md").write_text((out / "README.md").read_text() + "edited\n")
    with pytest.raises(InputError, match="README.md: changed since"):
        reproduced(tmp_path)


def test_a_replacement_killed_between_manifest_and_file_leaves_both_contents_its_own(tmp_path):
    (tmp_path / "f.txt").write_text("old")
    written = Written(tmp_path)
    written.record("f.txt")
    written.expect("f.txt", b"new")
    assert written.owns("f.txt")  # killed before the write: the old content
    (tmp_path / "f.txt").write_text("new")
    assert written.owns("f.txt")  # killed after it, before the record
    written.record("f.txt")
    (tmp_path / "f.txt").write_text("old")
    assert not written.owns("f.txt")  # once recorded, only the new
    assert Written(tmp_path, written.as_json()).as_json() == written.as_json()


def test_an_edited_published_page_or_figure_is_replaced_only_with_overwrite(fakes, tmp_path):
    out, docs = reproduced(tmp_path), tmp_path / "docs"
    docs.mkdir()
    publish_reproduction(out, docs)
    publish_reproduction(out, docs)  # its own page and figures: replaced
    page, figure = docs / "reproduction.md", docs / "figures" / "fake-a-figure.png"
    page.write_text(page.read_text() + "\nMy closing remark.\n")  # the first line stays afford's
    argv = ["reproduce", "--out", str(out), "--seeds", "0,1", "--only", ",".join(ONLY)]
    assert main([*argv, "--publish", str(docs)]) == 2  # refused before any work
    assert "My closing remark." in page.read_text()
    publish_reproduction(out, docs, overwrite=True)
    assert "My closing remark." not in page.read_text()
    figure.write_text("a picture of mine")
    with pytest.raises(InputError, match="fake-a-figure.png: changed since"):
        publish_reproduction(out, docs)
    assert figure.read_text() == "a picture of mine"
    publish_reproduction(out, docs, overwrite=True)
    assert figure.read_text() == "not really a png"
