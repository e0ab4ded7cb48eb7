"""The demo runs the whole loop at tiny scale and writes its report; its numbers are checked
against values recomputed here from the files it wrote."""

from __future__ import annotations

import json
import os

import matplotlib.image
import numpy as np
import pytest

from afford.cli import main
from afford.errors import InputError
from afford.experiments.demo import DemoConfig
from afford.experiments.figures import (
    ACCURACY_SERIES,
    accuracy_figure,
    relevance_figure,
    relevance_maps,
)
from afford.io.datasets import open_dataset
from afford.io.models import read_model

ARGV = [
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


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "demo"
    capture = pytest.MonkeyPatch()
    import io
    import sys

    stdout = io.StringIO()
    capture.setattr(sys, "stdout", stdout)
    try:
        code = main(["demo", "--out", str(out), *ARGV])
    finally:
        capture.undo()
    assert code == 0, stdout.getvalue()
    return out, json.loads(stdout.getvalue())


def _distinct_colours(path) -> int:
    pixels = matplotlib.image.imread(path)
    return len(np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0))


def test_demo_writes_its_report(demo):
    out, report = demo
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
    assert json.loads((out / "summary.json").read_text()) == report
    text = (out / "README.md").read_text()
    assert "held-out" in text and "relevance.png" in text
    # Pictures, not blank canvases.
    for name in ("accuracy_cv.png", "relevance.png", "scene00_predicted.png"):
        assert _distinct_colours(out / name) > 8, name


def test_demo_scores_are_those_of_its_model_on_its_data(demo):
    out, report = demo
    train, heldout = open_dataset(out / "train.zarr"), open_dataset(out / "heldout.zarr")
    assert report["train"]["done"] == 24 and report["heldout"]["done"] == 6
    # The exploration's success rates are the stored outcomes'.
    rates = train.outcomes.mean(axis=0)
    assert [report["train"]["success_rate"][n] for n in train.behaviour_names] == rates.tolist()
    # Held-out accuracy per behaviour: the saved model's predictions on the held-out episodes.
    model = read_model(out / "model.npz").model
    predicted = model.predict(heldout.features[heldout.done])
    truth = heldout.outcomes[heldout.done]
    accuracy = (predicted == truth).mean(axis=0)
    rows = report["evaluate"]["behaviours"]
    assert len(rows) == 7
    np.testing.assert_allclose([r["accuracy"] for r in rows], accuracy, rtol=1e-12)
    assert report["evaluate"]["mean"]["accuracy"] == pytest.approx(accuracy.mean(), rel=1e-12)
    assert [r["success_rate"] for r in report["learn"]["behaviours"]] == pytest.approx(rates)


def test_demo_text_for_the_terminal_says_the_report_numbers(demo):
    from afford.commands.demo import render_demo

    _, report = demo
    held = 100 * report["evaluate"]["mean"]["accuracy"]
    lines = render_demo(report).splitlines()
    assert lines[1].startswith(f"held-out accuracy {held:.1f} %")
    assert lines[2] == f"scene00: {report['scenes'][0]['agree']} of 7 behaviours predicted right"
    assert lines[-1].startswith(f"report: {report['out']}/README.md")


def test_demo_compares_the_new_scene_with_the_physics(demo):
    from afford.io.scenes import load_scene
    from afford.sim.episode import run_episode

    out, report = demo
    scene = report["scenes"][0]
    assert len(scene["predicted"]) == len(scene["actual"]) == 7
    assert scene["agree"] == sum(
        p == a for p, a in zip(scene["predicted"], scene["actual"], strict=True)
    )
    # The prediction is the saved model's on the saved range image.
    model = read_model(out / "model.npz").model
    image = np.load(out / "scene00_range.npy")
    assert model.predict_image(image).tolist() == scene["predicted"]
    # "actual" is what the physics gives in the saved scene, run with the scene's seed.
    seed = np.random.SeedSequence(0 + 2, spawn_key=(0,)).generate_state(1, np.uint64)[0]
    again = run_episode(load_scene(out / "scene00.json"), seed=int(seed))
    np.testing.assert_array_equal(again.range_image, image)
    assert [bool(s) for s in again.success] == scene["actual"]


def test_demo_figures_show_the_report_numbers(demo):
    out, report = demo
    rows = report["evaluate"]["behaviours"]
    figure = accuracy_figure(rows, title="held-out")
    (ax,) = figure.axes
    assert len(ax.containers) == len(ACCURACY_SERIES)
    for container, (key, _, _) in zip(ax.containers, ACCURACY_SERIES, strict=True):
        heights = [bar.get_height() for bar in container]
        np.testing.assert_allclose(heights, [100 * r[key] for r in rows])
    model = read_model(out / "model.npz").model
    maps = relevance_maps(model)
    drawn = [ax.get_images()[0].get_array() for ax in relevance_figure(model).axes]
    np.testing.assert_array_equal(np.stack(drawn), maps)


def test_relevance_maps_cover_exactly_the_selected_features_cells(demo):
    from afford.perception import feature_table

    out, _ = demo
    model = read_model(out / "model.npz").model
    maps = relevance_maps(model)
    table = feature_table(model.perception_configs()[0])
    assert maps.shape == (7, 360, 360)
    for b in range(7):
        covered = np.zeros((360, 360), bool)
        for index in model.selected_features_[b]:
            if model.relevance_[b, index] > 0:
                rec = table[index]
                covered[rec["row0"] : rec["row1"], rec["col0"] : rec["col1"]] = True
        np.testing.assert_array_equal(maps[b] > 0, covered)
        assert maps[b].max() == (1.0 if covered.any() else 0.0)


def test_an_existing_report_is_never_replaced_silently(demo, capsys):
    out, _ = demo
    assert main(["demo", "--out", str(out), *ARGV]) == 2
    assert "exists" in capsys.readouterr().err


def test_demo_refuses_bad_sizes(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path / "d"), "--train-episodes", "3"]) == 2
    assert "--train-episodes" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


@pytest.mark.parametrize(
    ("flags", "needles"),
    [
        (["--workers", "0"], ["--workers", "(got 0)"]),
        (["--workers", "100000"], ["--workers", "must be at most"]),
        (["--seed", str(2**64 - 1)], ["--seed", str(2**64 - 1), "seed + 1"]),
        (["--scenes", "101"], ["--scenes", "0..100"]),
        (["--train-episodes", "2000000"], ["--train-episodes", "20..1000000"]),
        (["--test-episodes", "2000000"], ["--test-episodes", "1..1000000"]),
    ],
)
def test_demo_refuses_a_bad_argument_before_creating_anything(flags, needles, tmp_path, capsys):
    """Not even the hidden build folder beside --out: the folder's own time stays as set."""
    then = 1_000_000_000 * 10**9
    os.utime(tmp_path, ns=(then, then))
    assert main(["demo", "--out", str(tmp_path / "d"), *flags]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and all(n in err for n in needles), err
    assert list(tmp_path.iterdir()) == []
    assert tmp_path.stat().st_mtime_ns == then  # nothing was created and removed again


def test_demo_config_checks_what_only_the_api_sets():
    with pytest.raises(InputError, match="sampler"):
        DemoConfig(sampler="pyramids")
    with pytest.raises(InputError, match="n_features"):
        DemoConfig(n_features=0)
    with pytest.raises(InputError, match="C: must be > 0"):
        DemoConfig(C=-1.0)


# -- replacing a report: only afford's, built beside the old one, swapped in at the end ------------


def _tree(folder):
    """Every file under ``folder`` with its bytes, to compare before and after."""
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


@pytest.fixture
def old_report(demo, tmp_path):
    """A copy of the demo's report in a folder of its own."""
    import shutil

    out = tmp_path / "report"
    shutil.copytree(demo[0], out, symlinks=True)
    return out


def _fake_build(work, out, config, progress):
    (work / "README.md").write_text("new report\n")
    return {"out": str(out), "fake": True}


def test_the_report_marks_itself_as_afford_s_last(demo):
    from afford._files import current_umask
    from afford.experiments.report import REPORT_FORMAT, REPORT_MARKER, foreign_report

    out, _ = demo
    marker = json.loads((out / REPORT_MARKER).read_text())
    assert marker["format"] == REPORT_FORMAT and marker["version"] == 1
    assert marker["experiment"] == "demo"
    assert sorted(marker["files"]) == sorted(
        p.name for p in out.iterdir() if p.name != REPORT_MARKER
    )
    assert foreign_report(out) is None
    # No hidden building or replaced folder is left beside the report.
    assert [p.name for p in out.parent.iterdir()] == [out.name]
    # Files and the folder get the umask's modes (mkstemp's 0600, mkdtemp's 0700 are not kept).
    mask = current_umask()
    assert (out / "README.md").stat().st_mode & 0o777 == 0o666 & ~mask
    assert out.stat().st_mode & 0o777 == 0o777 & ~mask


def test_overwrite_never_deletes_a_folder_afford_did_not_write(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "summary.json").write_text("{}")
    (folder / "thesis.tex").write_text("years of work")
    before = _tree(folder)
    assert main(["demo", "--out", str(folder), "--overwrite", *ARGV]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "is not an afford report" in err
    assert _tree(folder) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_overwrite_never_deletes_a_file_added_to_a_report(old_report, capsys):
    (old_report / "notes.txt").write_text("mine")
    before = _tree(old_report)
    assert main(["demo", "--out", str(old_report), "--overwrite", *ARGV]) == 2
    assert "holds notes.txt, which afford did not write" in capsys.readouterr().err
    assert _tree(old_report) == before


def test_overwrite_refuses_a_file_a_link_and_dot(old_report, tmp_path, monkeypatch, capsys):
    afile = tmp_path / "afile"
    afile.write_text("x")
    link = tmp_path / "link"
    link.symlink_to(old_report)
    before = _tree(old_report)
    monkeypatch.chdir(old_report)
    for out, words in (
        (afile, "is a regular file, not an afford demo report"),
        (link, "symbolic link"),
        (".", "names no folder of its own"),
    ):
        assert main(["demo", "--out", str(out), "--overwrite", *ARGV]) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and words in err, err
    assert afile.read_text() == "x" and link.is_symlink() and _tree(old_report) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "link", "report"]


def test_an_interrupted_demo_keeps_the_old_report_and_a_rerun_replaces_it(
    old_report, monkeypatch, capsys
):
    import afford.data
    from afford.experiments import demo as demo_module

    def interrupted(**kwargs):
        assert not str(kwargs["out"]).startswith(str(old_report) + "/")  # built beside
        raise KeyboardInterrupt

    before = _tree(old_report)
    monkeypatch.setattr(afford.data, "explore", interrupted)
    assert main(["demo", "--out", str(old_report), "--overwrite", *ARGV]) == 130
    err = capsys.readouterr().err
    assert f"the earlier report in {old_report} is unchanged" in err and "--resume" not in err
    assert _tree(old_report) == before
    assert [p.name for p in old_report.parent.iterdir()] == ["report"]
    # The rerun the message suggests is not refused, and swaps the new report in.
    monkeypatch.setattr(demo_module, "_build", _fake_build)
    assert main(["demo", "--out", str(old_report), "--overwrite", *ARGV]) == 0
    assert json.loads(capsys.readouterr().out) == {"out": str(old_report), "fake": True}
    assert sorted(p.name for p in old_report.iterdir()) == [".afford-report.json", "README.md"]
    assert (old_report / "README.md").read_text() == "new report\n"
    assert [p.name for p in old_report.parent.iterdir()] == ["report"]


def test_an_interrupted_new_demo_leaves_nothing(tmp_path, monkeypatch, capsys):
    import afford.data

    def interrupted(**kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(afford.data, "explore", interrupted)
    assert main(["demo", "--out", str(tmp_path / "new"), *ARGV]) == 130
    assert "nothing was kept" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_failed_swap_puts_the_old_report_back(old_report, monkeypatch):
    import os

    from afford.errors import InputError
    from afford.experiments import demo as demo_module
    from afford.experiments.report import ReportInterrupted

    before = _tree(old_report)
    real_rename = os.rename
    calls = []

    def rename(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:  # the new report's rename into place
            raise KeyboardInterrupt
        real_rename(src, dst)

    monkeypatch.setattr(demo_module, "_build", _fake_build)
    monkeypatch.setattr(os, "rename", rename)
    with pytest.raises(ReportInterrupted, match="earlier report .* is unchanged"):
        demo_module.run_demo(old_report, overwrite=True)
    monkeypatch.setattr(os, "rename", real_rename)
    assert _tree(old_report) == before
    assert [p.name for p in old_report.parent.iterdir()] == ["report"]
    # Without --overwrite an existing report is refused before any work.
    with pytest.raises(InputError, match="exists; pass --overwrite"):
        demo_module.run_demo(old_report)


def test_the_report_re_renders_byte_for_byte_from_its_results(demo, tmp_path):
    """README.md and every figure come back from results.json and the files it names alone."""
    from afford.experiments.demo import render_folder

    out, report = demo
    results = json.loads((out / "results.json").read_text())
    assert {k: results[k] for k in report} == report  # the summary, and what the figures need
    folder = tmp_path / "rendered"
    folder.mkdir()
    for name in ["results.json", *results["data_files"]]:
        (folder / name).write_bytes((out / name).read_bytes())
    rendered = render_folder(folder)
    assert rendered.figures == results["figures"]
    written = sorted(p.name for p in folder.iterdir())
    assert written == sorted(
        ["results.json", "README.md", *results["data_files"], *rendered.figures]
    )
    for name in ["README.md", *rendered.figures]:
        assert (folder / name).read_bytes() == (out / name).read_bytes(), name
    # A folder without a file its results name is refused before any figure is drawn.
    (folder / "scene00_paths.npz").unlink()
    for name in rendered.figures:
        (folder / name).unlink()
    with pytest.raises(InputError, match="lacks scene00_paths.npz"):
        render_folder(folder)
    assert not any((folder / name).exists() for name in rendered.figures)
