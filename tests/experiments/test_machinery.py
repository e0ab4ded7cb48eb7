"""The experiment machinery: registry, runner, reproduce (resume, README), caches, CLI errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import _fake_experiment
import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.cli import main
from afford.errors import InputError
from afford.experiments import registry
from afford.experiments.context import ExperimentContext, cache_key
from afford.experiments.critical import critical_value, mean_absolute_error
from afford.experiments.paper import TABLE1_CRITICAL_SLOPES_DEG, TABLE2_CRITICAL_WIDTHS_M, table_mae
from afford.experiments.reproduce import parse_seeds, run_reproduce
from afford.experiments.runner import run_experiment
from afford.experiments.sweeps import SweepResult, scene_seed


@pytest.fixture
def fakes(monkeypatch):
    for name in ("fake-a", "fake-b"):
        monkeypatch.setitem(
            registry.EXPERIMENTS,
            name,
            registry.Experiment(name=name, section="test", title=name, module="_fake_experiment"),
        )
    _fake_experiment.RUNS.clear()
    _fake_experiment.FAIL_ONCE.clear()
    return _fake_experiment


def test_every_registered_experiment_has_sizes_for_both_scales():
    for experiment in registry.EXPERIMENTS.values():
        module = experiment.load()
        assert set(module.SIZES) == {"quick", "paper"}, experiment.name
        assert callable(module.run)


def test_unknown_experiment_and_scale_are_input_errors(tmp_path):
    with pytest.raises(InputError, match="unknown experiment"):
        run_experiment("nope", out=tmp_path / "x")
    with pytest.raises(InputError, match="--scale"):
        run_experiment("clutter", scale="huge", out=tmp_path / "x")
    with pytest.raises(InputError, match="--seed"):
        run_experiment("clutter", seed=-1, out=tmp_path / "x")
    with pytest.raises(InputError, match="--workers"):
        run_experiment("clutter", workers=0, out=tmp_path / "x")
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "argv, field",
    [
        (["experiment", "nope"], "NAME"),
        (["experiment"], "NAME"),
        (["experiment", "clutter", "--scale", "huge"], "--scale"),
        (["experiment", "clutter", "--seed", "-3"], "--seed"),
        (["reproduce", "--seeds", "0,x"], "--seeds"),
        (["reproduce", "--seeds", "1,1"], "--seeds"),
        (["reproduce", "--seeds", ""], "--seeds"),
        (["reproduce", "--only", "clutter,nope"], "--only"),
        (["reproduce", "--scale", "medium"], "--scale"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(argv, field, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"error: {field}"), err
    assert not (tmp_path / "o").exists()


def test_reproduce_refuses_a_folder_it_did_not_write(tmp_path, capsys):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    assert main(["reproduce", "--out", str(tmp_path / "mine")]) == 2
    assert "not an afford reproduce folder" in capsys.readouterr().err
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["notes.txt"]


def test_experiment_list_names_every_experiment(capsys):
    assert main(["experiment", "--list", "--json"]) == 0
    names = [row["name"] for row in json.loads(capsys.readouterr().out)]
    assert names == list(registry.EXPERIMENTS)
    assert names[0] == "clutter"


def test_run_experiment_writes_report_results_and_refuses_to_overwrite(fakes, tmp_path):
    results = run_experiment("fake-a", scale="paper", seed=2, out=tmp_path)
    folder = tmp_path / "fake-a"
    stored = json.loads((folder / "results.json").read_text())
    assert stored["experiment"] == "fake-a" and stored["scale"] == "paper" and stored["seed"] == 2
    assert stored["value"] == pytest.approx(0.95) and stored["sizes"] == {"value": 0.75}
    assert stored["versions"]["afford"] and stored["command"].startswith("afford experiment")
    report = (folder / "report.md").read_text()
    assert "| value | 60.0 % | 95.0 % |" in report and "## Body" in report
    assert results["report"] == str(folder)
    # The wall time by part: the memo computed, the rest "other"; they add up to the wall.
    parts = stored["wall_parts_s"]
    assert set(parts) == {"memo", "other"}
    assert sum(parts.values()) == pytest.approx(stored["wall_s"], abs=0.2)
    assert "- wall time: " in report and "other " in report
    with pytest.raises(InputError, match="exists"):
        run_experiment("fake-a", scale="paper", seed=2, out=tmp_path)
    run_experiment("fake-a", scale="paper", seed=2, out=tmp_path, overwrite=True)
    assert fakes.RUNS["fake-a"] == 2
    again = json.loads((folder / "results.json").read_text())
    assert set(again["wall_parts_s"]) == {"other"}  # the memo came from the cache


def test_a_killed_reproduce_resumes_without_redoing_finished_parts(fakes, tmp_path):
    out = tmp_path / "repro"
    fakes.FAIL_ONCE.add("fake-b")
    with pytest.raises(KeyboardInterrupt):
        run_reproduce(scale="quick", seeds=[0, 1], out=out, only=["fake-a", "fake-b"])
    assert fakes.RUNS == {"fake-a": 2}
    assert not (out / "README.md").exists()
    summary = run_reproduce(scale="quick", seeds=[0, 1], out=out, only=["fake-a", "fake-b"])
    assert fakes.RUNS == {"fake-a": 2, "fake-b": 2}  # fake-a's two seeds were not rerun
    assert summary["skipped"] == ["fake-a seed 0", "fake-a seed 1"]
    row = summary["experiments"]["fake-b"]["headline"][0]
    assert row["values"] == pytest.approx([0.5, 0.6]) and row["mean"] == pytest.approx(0.55)
    assert row["std"] == pytest.approx(np.std([0.5, 0.6], ddof=1))
    readme = (out / "README.md").read_text()
    assert "| value | 60.0 % | 55.0 % ± 7.1 | 50.0 %, 60.0 % |" in readme
    assert "runs/seed-0/fake-b/figure.png" in readme
    # The experiment's own part over the seeds, from each seed's results in seed order.
    assert readme.count("Across seeds: 0.50, 0.60\n") == 2
    # Another scale into the same folder is refused, nothing run.
    with pytest.raises(InputError, match="--scale"):
        run_reproduce(scale="paper", seeds=[0], out=out, only=["fake-a"])
    assert fakes.RUNS == {"fake-a": 2, "fake-b": 2}


def test_equal_values_over_seeds_have_a_spread_of_exactly_zero():
    from afford.experiments.reproduce import aggregate_runs

    head = {"name": "x", "unit": "m", "ours": 0.19, "paper": None}
    runs = [
        {
            "headline": [head],
            "title": "t",
            "section": "s",
            "command": "c",
            "wall_s": 1.0,
            "figures": [],
            "seed": seed,
        }
        for seed in (0, 1, 2)
    ]
    row = aggregate_runs("clutter", runs)["headline"][0]
    assert row["std"] == 0.0 and row["mean"] == pytest.approx(0.19)


def test_parse_seeds():
    assert parse_seeds("0, 1,2") == [0, 1, 2]
    for bad in ("", "a", "-1", "1,1", str(2**32)):
        with pytest.raises(InputError, match="--seeds"):
            parse_seeds(bad)


def test_cache_key_depends_on_every_value():
    base = {"sampler": "ramp", "episodes": 300, "robot": {"body_height_m": 0.215}}
    assert cache_key(base) == cache_key(dict(reversed(list(base.items()))))
    assert cache_key(base) != cache_key({**base, "episodes": 301})
    assert cache_key(base) != cache_key({**base, "robot": {"body_height_m": 0.3}})


def test_critical_value_first_failure_and_recoveries():
    values = [10, 11, 12, 13, 14, 15]
    assert critical_value(values, [1, 1, 1, 1, 1, 1])["critical"] is None
    assert critical_value(values, [0, 0, 0, 0, 0, 0])["critical"] == 10
    monotone = critical_value(values, [1, 1, 0, 0, 0, 0])
    assert monotone == {"critical": 12, "monotone": True, "recoveries": [], "last_afforded": 11}
    flips = critical_value(values, [1, 1, 0, 1, 0, 0])
    assert flips["critical"] == 12 and not flips["monotone"] and flips["recoveries"] == [13]
    with pytest.raises(ValueError):
        critical_value([2, 1], [1, 1])
    assert mean_absolute_error([(1.0, 2.0), (None, 3.0), (4.0, 4.5)]) == (0.75, 2)


def test_the_paper_tables_mean_errors_are_those_the_issue_counts():
    # Recomputed from the tables as printed: 1.2 deg over 20 cells, 2.0 cm over 21.
    assert table_mae(TABLE1_CRITICAL_SLOPES_DEG) == (pytest.approx(1.2), 20)
    assert table_mae(TABLE2_CRITICAL_WIDTHS_M) == (pytest.approx(0.02), 21)


def test_scene_seeds_depend_on_seed_label_and_index_only():
    assert scene_seed(0, "ramps", 3) == scene_seed(0, "ramps", 3)
    assert (
        len(
            {
                scene_seed(0, "ramps", 3),
                scene_seed(1, "ramps", 3),
                scene_seed(0, "gaps", 3),
                scene_seed(0, "ramps", 4),
            }
        )
        == 4
    )


def test_sweep_results_round_trip_through_arrays():
    result = SweepResult(
        success=np.array([[True] * 7, [False] * 7]),
        ran=np.ones(7, bool),
        reasons=[["ok"] * 7, ["stuck"] * 7],
        features=np.ones((2, 3900), np.float32),
    )
    back = SweepResult.from_arrays(result.arrays())
    assert np.array_equal(back.success, result.success) and back.reasons == result.reasons
    assert np.array_equal(back.features, result.features)


def test_context_sweep_is_cached_and_workers_do_not_change_it(tmp_path):
    from afford.sim.scene import Box, Scene

    scenes = [
        Scene(objects=(Box(center=(0.6 + 0.3 * k, 0.0), size=(0.3, 0.6, 0.4)),)) for k in range(3)
    ]
    ctx = ExperimentContext(
        name="t",
        scale="quick",
        seed=0,
        folder=tmp_path,
        data_dir=tmp_path / "data",
        sizes={},
        workers=2,
    )
    first = ctx.sweep("boxes", scenes, behaviours=(3,))
    assert first.success[:, 3].tolist() == [False, False, True]  # the 0.7 m drive meets the box
    assert first.features.shape == (3, 3900)
    cached = list((tmp_path / "data" / "sweeps").iterdir())
    assert len(cached) == 1
    import os

    import numba

    threads, variable = numba.get_num_threads(), os.environ.get("NUMBA_NUM_THREADS")
    serial = ExperimentContext(
        name="t",
        scale="quick",
        seed=0,
        folder=tmp_path,
        data_dir=tmp_path / "serial",
        sizes={},
        workers=1,
    ).sweep("boxes", scenes, behaviours=(3,))
    assert np.array_equal(serial.features, first.features)
    # Run in this process, the sweep leaves the thread settings alone (a later ReliefF uses them).
    assert (numba.get_num_threads(), os.environ.get("NUMBA_NUM_THREADS")) == (threads, variable)
    assert np.array_equal(serial.success, first.success)
    again = ctx.sweep("boxes", scenes, behaviours=(3,))
    assert np.array_equal(again.features, first.features)


@pytest.mark.parametrize("workers", [1, 2])
def test_memo_map_keeps_each_job_and_reads_it_back(tmp_path, workers):
    def context() -> ExperimentContext:
        return ExperimentContext(name="t", scale="quick", seed=0, folder=tmp_path,
                                 data_dir=tmp_path / "data", sizes={}, workers=workers)  # fmt: skip

    jobs = [(f"job-{k}", {"k": k}, -k) for k in range(3)]
    ctx = context()
    assert ctx.memo_map(abs, jobs, "jobs") == [0, 1, 2]
    assert all(ctx.memo_path(label, key).exists() for label, key, _ in jobs)
    # Read back, not computed again: a stored value wins over what compute would give now.
    ctx.memo_path("job-1", {"k": 1}).write_text("7")
    assert context().memo_map(abs, jobs, "jobs") == [0, 7, 2]


def test_experiment_command_runs_and_prints_json(tmp_path, quick_clutter_model, experiment_cache):
    # The clutter headline at quick scale, through the installed command, end to end. Its cache
    # (OUT/data) is the session's, where the quick clutter dataset and model already are: the
    # exploration and the learning are tested elsewhere, and the suite's time is a budget.
    out = tmp_path / "exp"
    out.mkdir()
    (out / "data").symlink_to(experiment_cache, target_is_directory=True)
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "afford",
            "experiment",
            "clutter",
            "--out",
            str(out),
            "--json",
            "--workers",
            "2",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    results = json.loads(done.stdout)
    assert results["experiment"] == "clutter" and len(results["accuracy"]) == 7
    mean = results["headline"][0]
    assert mean["paper"] == 0.87 and 0.5 < mean["ours"] <= 1.0
    for row in results["accuracy"]:
        assert row["accuracy"] >= row["baseline"] - 0.1  # no worse than guessing, give or take
    assert (out / "clutter" / "accuracy.png").stat().st_size > 1000
    report = (out / "clutter" / "report.md").read_text()
    assert "5-fold cross-validation" in report
    assert not missing_numbers(report, results)


def test_publish_writes_one_page_with_the_figures_and_replaces_only_its_own(fakes, tmp_path):
    from afford.experiments.publish import PAGE_MARKER, publish_reproduction

    out, docs = tmp_path / "repro", tmp_path / "docs"
    docs.mkdir()
    run_reproduce(scale="quick", seeds=[3], out=out, only=["fake-a", "fake-b"])
    written = publish_reproduction(out, docs)
    page = (docs / "reproduction.md").read_text()
    assert page.startswith(PAGE_MARKER + "\n")
    assert "## fake-a: fake-a (test)" in page and "\n#### Body\n" in page
    assert "![a figure](figures/fake-b-figure.png)" in page
    assert (docs / "figures" / "fake-a-figure.png").read_text() == "not really a png"
    assert len(written["figures"]) == 2
    assert "Across seeds" not in page  # one seed: nothing across seeds
    publish_reproduction(out, docs)  # its own page and figures: replaced
    (docs / "figures" / "fake-a-figure.png").unlink()
    (docs / "figures" / "fake-a-figure.png").write_text("a user's picture")
    (docs / "figures" / ".afford-reproduction.json").write_text('{"files": []}')
    with pytest.raises(InputError, match="not written by it"):
        publish_reproduction(out, docs)
    assert (docs / "figures" / "fake-a-figure.png").read_text() == "a user's picture"
    (docs / "reproduction.md").write_text("# my own notes\n")
    assert main(["reproduce", "--out", str(out), "--publish", str(docs)]) == 2
    assert (docs / "reproduction.md").read_text() == "# my own notes\n"


def test_an_interrupted_experiment_says_what_is_left(fakes, tmp_path, capsys):
    fakes.FAIL_ONCE.add("fake-a")
    assert main(["experiment", "fake-a", "--out", str(tmp_path)]) == 130
    err = capsys.readouterr().err
    assert "interrupted: nothing was kept" in err and "run it again" in err
    assert "stays cached in" in err and not (tmp_path / "fake-a").exists()
    assert main(["experiment", "fake-a", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fake-a" / "report.md").is_file()


def test_finished_only_writes_the_readme_from_finished_reports_and_runs_nothing(fakes, tmp_path):
    out = tmp_path / "repro"
    with pytest.raises(InputError, match="--out"):  # no reproduction there yet
        run_reproduce(scale="quick", seeds=[0], out=out, finished_only=True, only=["fake-a"])
    assert not out.exists()
    run_reproduce(scale="quick", seeds=[0, 1], out=out, only=["fake-a"])
    run_reproduce(scale="quick", seeds=[1], out=out, only=["fake-b"])
    runs = dict(fakes.RUNS)
    summary = run_reproduce(
        scale="quick", seeds=[0, 1, 2], out=out, only=["fake-a", "fake-b"], finished_only=True
    )
    assert fakes.RUNS == runs  # nothing run
    assert summary["missing"] == ["fake-a seed 2", "fake-b seed 0", "fake-b seed 2"]
    assert summary["experiments"]["fake-a"]["seeds"] == [0, 1]
    assert summary["experiments"]["fake-b"]["headline"][0]["values"] == pytest.approx([0.6])
    readme = (out / "README.md").read_text()
    assert (
        "--finished-only" in readme
        and "Not finished yet, so not in this page: fake-a seed 2" in readme
    )
    assert "[seed 1](runs/seed-1/fake-b/report.md)" in readme and "Seeds finished: 1." in readme
    assert "runs/seed-1/fake-b/figure.png" in readme  # its first finished seed's figure
    with pytest.raises(InputError, match="no finished report"):
        run_reproduce(scale="quick", seeds=[5], out=out, only=["fake-a"], finished_only=True)
    assert (
        main(
            [
                "reproduce",
                "--out",
                str(out),
                "--seeds",
                "0,1,2",
                "--only",
                "fake-a,fake-b",
                "--finished-only",
                "--json",
            ]
        )
        == 0
    )
    assert fakes.RUNS == runs


def test_a_report_removes_only_the_building_folders_of_dead_processes(tmp_path):
    from afford.data.preflight import owned_name
    from afford.experiments.report import REPORT_MARKER, write_report

    gone = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        check=True,
        capture_output=True,
        text=True,
    )
    dead_pid = int(gone.stdout)
    out = tmp_path / "exp"
    mine = owned_name(out, ".building-")  # .exp.building-<host>-<this pid>-<random>
    host = mine[len(".exp.building-") :].rsplit("-", 2)[0]

    def named(owner_host, pid):
        return f".exp.building-{owner_host}-{pid}-0123abcd"

    folders = {
        "dead": named(host, dead_pid),  # a killed run: removed
        "alive": named(host, os.getppid()),  # another run building now: kept
        "elsewhere": named(host + "-other", dead_pid),  # another host's: kept
        "unknown": ".exp.building-0123abcd",  # no owner in the name (an older afford): kept
    }
    for name in folders.values():
        (tmp_path / name).mkdir()

    def build(work):
        assert work.name.startswith(f".exp.building-{host}-{os.getpid()}-")
        (work / "report.md").write_text("# done\n")
        return "built"

    assert write_report(out, build, experiment="exp") == "built"
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == sorted([folders["alive"], folders["elsewhere"], folders["unknown"], "exp"])
    # Nothing of the building is part of the finished report.
    assert sorted(p.name for p in out.iterdir()) == [REPORT_MARKER, "report.md"]


def test_wall_parts_count_each_second_once_in_the_innermost_part(tmp_path, monkeypatch):
    from afford.experiments import context as context_module
    from afford.experiments.context import ExperimentContext

    clock = iter([0.0, 1.0, 4.0, 10.0]).__next__  # memo starts, explore 1-4 s, memo ends
    monkeypatch.setattr(context_module.time, "perf_counter", clock)
    ctx = ExperimentContext(
        name="x", scale="quick", seed=0, folder=tmp_path, data_dir=tmp_path, sizes={}
    )

    def compute():
        with ctx.timed("explore"):
            pass
        return {"done": True}

    assert ctx.memo("nested", {"a": 1}, compute) == {"done": True}
    assert ctx.wall_parts_s == {"explore": 3.0, "memo": 7.0}
