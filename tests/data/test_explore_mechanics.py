"""The store's mechanics (blocks, crash, resume, refusals, overwrite) on a fake episode function.

The episode function is a deterministic stand-in (``_explore_fakes``) so that these run in
seconds; ``test_explore_real.py`` runs the same rules on the real pipeline.
"""

from __future__ import annotations

import functools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import zarr
from _compare import ARRAYS, arrays, assert_same_arrays, attrs
from _explore_fakes import CONFIGS, IMAGE_SHAPE, N_FEATURES, fake_episode, swallowing_episode
from _explore_fakes import run_fake as explore_fake

from afford.data import ExplorationInterrupted, open_dataset
from afford.data import store as store_module
from afford.data.backends import EpisodeFailed
from afford.data.records import episode_seed
from afford.errors import InputError
from afford.io.datasets import SCHEMA_VERSION

#: Ten fake episodes in blocks of three.
run_fake = functools.partial(explore_fake, episodes=10)


def assert_same_data(a: Path, b: Path) -> None:
    assert_same_arrays(a, b)
    assert attrs(a) == attrs(b)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted serial run of 10 fake episodes in blocks of 3."""
    out = tmp_path_factory.mktemp("ref") / "ref.zarr"
    summary = run_fake(out)
    assert summary["done"] == 10 and summary["episodes_run"] == 10
    return out


def test_scenes_are_listed_lazily(reference, tmp_path, monkeypatch):
    ds = open_dataset(reference)
    assert len(ds.scenes) == 10
    assert ds.scene_json(4) == json.dumps({"episode": 4, "params": {}})
    monkeypatch.setenv("AFFORD_FAKE_FAIL_AT", "4")
    out = tmp_path / "partial.zarr"
    with pytest.raises(EpisodeFailed):
        run_fake(out)
    partial = open_dataset(out)
    assert partial.scenes[4] is None and partial.scenes[-1] is None
    with pytest.raises(InputError, match="not done"):
        partial.scene_json(4)
    with pytest.raises(IndexError):
        partial.scenes[10]


def test_reference_holds_every_episode(reference):
    ds = open_dataset(reference)
    assert ds.n_episodes == 10 and ds.done.all()
    assert ds.range_images.shape == (10, *IMAGE_SHAPE)
    assert ds.range_images.dtype == np.float32
    assert ds.features.shape == (10, N_FEATURES) and ds.features.dtype == np.float32
    assert ds.outcomes.dtype == np.int8 and set(np.unique(ds.outcomes)) <= {0, 1}
    assert ds.effects.shape == (10, 7, 3)
    assert ds.episode_seed.dtype == np.uint64
    assert [int(s) for s in ds.episode_seed] == [episode_seed(3, k) for k in range(10)]
    # Each stored episode equals a direct call of the episode function for its index.
    for k in (0, 4, 9):
        record = fake_episode(k, store_module.run_config_from_attrs(ds.attrs))
        np.testing.assert_array_equal(ds.features[k], record.features)
        np.testing.assert_array_equal(ds.outcomes[k], record.outcomes)
        np.testing.assert_array_equal(ds.range_images[k], record.range_image)
        assert ds.scene_json(k) == record.scene_json
    assert ds.effect_names == ["dx_m", "dy_m", "dyaw_deg"]
    assert ds.behaviour_names == [f"b{i}" for i in range(7)]
    for key in (
        "schema_version",
        "dataset_id",
        "sampler",
        "params",
        "seed",
        "robot",
        "scanner",
        "sim",
        "feature_config",
        "versions",
        "created",
        "effect_names",
    ):
        assert key in ds.attrs
    assert ds.attrs["versions"]["mujoco"]


def test_progress_counts_the_episodes_done_of_the_run(tmp_path, monkeypatch):
    calls: list[tuple[int, int, str]] = []

    def progress(done: int, total: int, message: str) -> None:
        calls.append((done, total, message))

    run_fake(tmp_path / "p.zarr", progress=progress)
    assert calls == [(k, 10, "exploring") for k in range(11)]
    # A resumed run starts from the episodes already done.
    monkeypatch.setenv("AFFORD_FAKE_FAIL_AT", "7")
    with pytest.raises(EpisodeFailed):
        run_fake(tmp_path / "q.zarr")
    monkeypatch.delenv("AFFORD_FAKE_FAIL_AT")
    calls.clear()
    run_fake(tmp_path / "q.zarr", resume=True, progress=progress)
    assert calls == [(k, 10, "exploring") for k in range(6, 11)]


def test_chunks_are_blocks(reference):
    group = zarr.open_group(str(reference), mode="r")
    for name in ARRAYS:
        assert group[name].chunks[0] == 3, name


def test_two_workers_equal_one(reference, tmp_path):
    out = tmp_path / "pool.zarr"
    summary = run_fake(out, workers=2)
    assert summary["workers"] == 2 and summary["done"] == 10
    assert_same_data(reference, out)


def test_block_size_does_not_change_the_data(reference, tmp_path):
    out = tmp_path / "b4.zarr"
    run_fake(out, block_size=4)
    left, right = arrays(reference), arrays(out)
    for name in ARRAYS:
        np.testing.assert_array_equal(left[name], right[name], err_msg=name)
    assert open_dataset(out).attrs["dataset_id"] == open_dataset(reference).attrs["dataset_id"]


def test_injected_failure_then_resume_equals_uninterrupted(reference, tmp_path, monkeypatch):
    out = tmp_path / "crash.zarr"
    monkeypatch.setenv("AFFORD_FAKE_FAIL_AT", "7")
    with pytest.raises(EpisodeFailed, match="episode 7"):
        run_fake(out)
    done = open_dataset(out).done
    # Blocks 0 and 1 (episodes 0-5) were written; block 2 failed midway and counts nothing.
    assert done.tolist() == [True] * 6 + [False] * 4
    outcomes = open_dataset(out).outcomes
    assert (outcomes[6:] == -1).all()
    monkeypatch.delenv("AFFORD_FAKE_FAIL_AT")
    summary = run_fake(out, resume=True)
    assert summary["resumed"] and summary["episodes_run"] == 4
    assert_same_data(reference, out)


def test_injected_failure_in_pool_then_resume(reference, tmp_path, monkeypatch):
    out = tmp_path / "crash2.zarr"
    monkeypatch.setenv("AFFORD_FAKE_FAIL_AT", "4")
    with pytest.raises(EpisodeFailed, match="episode 4"):
        run_fake(out, workers=2)
    assert not open_dataset(out).done[3:6].any()
    monkeypatch.delenv("AFFORD_FAKE_FAIL_AT")
    run_fake(out, resume=True, workers=2)
    assert_same_data(reference, out)


def test_sigkill_midway_then_resume_equals_uninterrupted(reference, tmp_path):
    out = tmp_path / "killed.zarr"
    here = Path(__file__).parent
    script = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from _explore_fakes import slow_episode\n"
        "from afford.data import explore\n"
        f"explore(out=sys.argv[2], sampler='fake', episodes=10, seed=3, block_size=3, "
        f"workers=1, episode_fn=slow_episode, **{CONFIGS!r})\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script, str(here), str(out)])
    try:
        deadline = time.monotonic() + 60
        done = 0
        while time.monotonic() < deadline and child.poll() is None:
            if (out / "done" / "zarr.json").exists():
                done = int(np.asarray(zarr.open_group(str(out), mode="r")["done"][:]).sum())
                if done >= 3:
                    break
            time.sleep(0.02)
        assert child.poll() is None, "the run finished before it could be killed"
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL
    done = open_dataset(out).done
    assert 3 <= done.sum() < 10 and done.sum() % 3 == 0
    summary = run_fake(out, resume=True)
    assert summary["episodes_run"] == 10 - int(done.sum())
    assert_same_data(reference, out)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"seed": 4}, "seed"),
        ({"episodes": 11}, "number of episodes"),
        ({"sampler": "other"}, "sampler"),
        ({"params": {"scale": 2.0}}, "sampler parameters"),
        ({"sim": {"dt": 0.002}}, "sim"),
        ({"features": {"grid": 6}}, "feature config"),
        ({"block_size": 5}, "blocks of 3"),
    ],
)
def test_resume_with_changed_config_is_refused(reference, tmp_path, change, message):
    out = tmp_path / "copy.zarr"
    import shutil

    shutil.copytree(reference, out)
    before = arrays(out)
    with pytest.raises(InputError, match=message):
        run_fake(out, resume=True, **change)
    after = arrays(out)
    for name in ARRAYS:
        np.testing.assert_array_equal(before[name], after[name])


def test_resume_of_a_complete_run_does_nothing(reference, tmp_path):
    import shutil

    out = tmp_path / "copy.zarr"
    shutil.copytree(reference, out)
    summary = run_fake(out, resume=True)
    assert summary["episodes_run"] == 0 and summary["done"] == 10


def test_resume_without_a_dataset_starts_one(tmp_path):
    summary = run_fake(tmp_path / "new.zarr", resume=True, episodes=4)
    assert summary["done"] == 4 and not summary["resumed"]


def test_existing_path_needs_a_flag(reference, tmp_path):
    out = tmp_path / "x.zarr"
    run_fake(out, episodes=3)
    with pytest.raises(InputError, match="exists; pass --resume"):
        run_fake(out, episodes=3)


def test_overwrite_replaces_an_afford_dataset(reference, tmp_path):
    out = tmp_path / "x.zarr"
    run_fake(out, episodes=4, seed=9)
    run_fake(out, overwrite=True)
    assert_same_data(reference, out)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("kind", ["foreign_dir", "file", "foreign_zarr", "empty_dir"])
def test_overwrite_never_deletes_what_is_not_a_dataset(tmp_path, kind):
    out = tmp_path / "thing"
    if kind == "foreign_dir":
        out.mkdir()
        (out / "notes.txt").write_text("precious")
    elif kind == "file":
        out.write_text("precious")
    elif kind == "foreign_zarr":
        group = zarr.create_group(str(out), zarr_format=3, attributes={"owner": "someone"})
        group.create_array("x", shape=(3,), dtype="f4")
    else:
        out.mkdir()
    with pytest.raises(InputError, match="not an afford dataset"):
        run_fake(out, overwrite=True)
    assert out.exists()
    if kind == "foreign_dir":
        assert (out / "notes.txt").read_text() == "precious"
    if kind == "file":
        assert out.read_text() == "precious"


def test_resume_and_overwrite_together_refused(tmp_path):
    with pytest.raises(InputError, match="--overwrite"):
        run_fake(tmp_path / "x.zarr", resume=True, overwrite=True)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"episodes": 0}, "--episodes"),
        ({"seed": -1}, "--seed"),
        ({"workers": 0}, "--workers"),
        ({"backend": "dask"}, "--backend"),
        ({"block_size": 0}, "--block-size"),
        ({"ray_address": "auto"}, "--ray-address"),
        ({"params": ["scale=2"]}, "params"),  # key=value strings are the command line's to parse
    ],
)
def test_bad_arguments(tmp_path, kwargs, field):
    with pytest.raises(InputError) as error:
        run_fake(tmp_path / "x.zarr", **kwargs)
    assert error.value.field == field
    assert not (tmp_path / "x.zarr").exists()


def test_missing_parent_folder(tmp_path):
    with pytest.raises(InputError, match="folder does not exist"):
        run_fake(tmp_path / "nope" / "x.zarr")


def test_a_second_writer_is_refused(reference, tmp_path):
    import shutil

    out = tmp_path / "copy.zarr"
    shutil.copytree(reference, out)
    with store_module.writer_lock(out):
        with pytest.raises(InputError, match="another afford process"):
            run_fake(out, resume=True)
        with pytest.raises(InputError, match="another afford process"):
            run_fake(out, overwrite=True, seed=5)
    assert_same_data(reference, out)


def _corrupt(path: Path, how: str) -> None:
    meta = path / "zarr.json"
    if how == "garbled_root":
        meta.write_text("{not json")
    elif how == "missing_array":
        import shutil

        shutil.rmtree(path / "features")
    elif how == "newer_schema":
        data = json.loads(meta.read_text())
        data["attributes"]["schema_version"] = SCHEMA_VERSION + 1
        meta.write_text(json.dumps(data))
    elif how == "wrong_shape":
        data = json.loads((path / "outcomes" / "zarr.json").read_text())
        data["shape"][0] = 99
        (path / "outcomes" / "zarr.json").write_text(json.dumps(data))
    elif how == "garbled_array":
        (path / "done" / "zarr.json").write_text("][")


@pytest.mark.parametrize(
    ("how", "message"),
    [
        ("garbled_root", "not valid JSON"),
        ("missing_array", "array 'features' is missing"),
        ("newer_schema", "upgrade afford"),
        ("wrong_shape", "array 'outcomes' has shape"),
        ("garbled_array", "corrupt"),
    ],
)
def test_corrupt_datasets_give_clear_errors(reference, tmp_path, how, message):
    import shutil

    out = tmp_path / "bad.zarr"
    shutil.copytree(reference, out)
    _corrupt(out, how)
    with pytest.raises(InputError, match=message):
        open_dataset(out)
    with pytest.raises(InputError, match=message):
        run_fake(out, resume=True)


def test_damaged_chunk_is_reported_on_read(reference, tmp_path):
    import shutil

    out = tmp_path / "bad.zarr"
    shutil.copytree(reference, out)
    chunk = next(p for p in (out / "features").rglob("*") if p.is_file() and p.name != "zarr.json")
    chunk.write_bytes(b"garbage")
    with pytest.raises(InputError, match="array 'features' cannot be read"):
        _ = open_dataset(out).features


def test_damaged_done_chunk_is_reported_on_resume(reference, tmp_path):
    import shutil

    out = tmp_path / "bad.zarr"
    shutil.copytree(reference, out)
    chunk = next(p for p in (out / "done").rglob("*") if p.is_file() and p.name != "zarr.json")
    chunk.write_bytes(b"garbage")
    with pytest.raises(InputError, match="array 'done' cannot be read"):
        run_fake(out, resume=True)


@pytest.mark.parametrize("kind", ["missing", "file", "foreign_dir", "foreign_zarr", "empty_dir"])
def test_foreign_paths_give_clear_errors(tmp_path, kind):
    out = tmp_path / "thing"
    expected = {
        "missing": "does not exist",
        "file": "is a file",
        "foreign_dir": "has no zarr.json",
        "foreign_zarr": "not an afford dataset",
        "empty_dir": "is empty",
    }[kind]
    if kind == "file":
        out.write_text("x")
    elif kind == "foreign_dir":
        out.mkdir()
        (out / "a.txt").write_text("x")
    elif kind == "foreign_zarr":
        zarr.create_group(str(out), zarr_format=3)
    elif kind == "empty_dir":
        out.mkdir()
    with pytest.raises(InputError, match=expected):
        open_dataset(out)


def test_opens_with_plain_zarr_and_xarray(reference):
    group = zarr.open_group(str(reference), mode="r")
    assert group.attrs["afford_format"] == "afford.exploration"
    json.loads(str(group["scenes"][2]))
    xarray = pytest.importorskip("xarray")
    ds = xarray.open_zarr(str(reference), consolidated=False)
    assert ds["features"].dims == ("episode", "feature")
    assert ds["range_images"].dims == ("episode", "row", "col")
    assert list(ds["behaviour"].values) == [f"b{i}" for i in range(7)]
    np.testing.assert_array_equal(ds["outcomes"].values, open_dataset(reference).outcomes)
    via_method = open_dataset(reference).to_xarray()
    assert via_method.attrs["dataset_id"] == ds.attrs["dataset_id"]


def test_dataset_summary_counts_the_stored_outcomes(reference, tmp_path):
    from afford.data import summarise_dataset

    ds = open_dataset(reference)
    summary = summarise_dataset(ds)
    assert summary["episodes"] == 10 and summary["done"] == 10 and summary["complete"]
    outcomes = ds.outcomes
    for i, name in enumerate(ds.behaviour_names):
        balance = summary["class_balance"][name]
        assert balance["success"] == int(outcomes[:, i].sum())
        assert balance["success"] + balance["fail"] == 10
        assert balance["success_rate"] == round(float(outcomes[:, i].mean()), 4)
    files = [p for p in Path(reference).rglob("*") if p.is_file()]
    assert summary["size_bytes"] == sum(p.stat().st_size for p in files)
    json.dumps(summary, allow_nan=False)


def test_dataset_figure_draws_the_stored_images_and_outcomes(reference):
    from afford.data.plot import OUTCOME_COLOURS, dataset_figure, outcome_order, shown_episodes

    ds = open_dataset(reference)
    figure = dataset_figure(ds, n_images=4)
    shown = shown_episodes(ds.done, 4)
    assert shown.tolist() == [0, 3, 6, 9]
    order = outcome_order(ds.behaviour_names)
    images = [ax for ax in figure.axes if ax.get_title().startswith("episode")]
    assert [ax.get_title() for ax in images] == [f"episode {k}" for k in shown]
    strips = [ax for ax in figure.axes if len(ax.get_xticklabels()) == 7]
    assert len(strips) == 4
    for ax, strip, k in zip(images, strips, shown, strict=True):
        np.testing.assert_array_equal(ax.get_images()[0].get_array(), ds.range_images[k])
        colours = strip.get_images()[0].get_array()[0]
        np.testing.assert_array_equal(colours, OUTCOME_COLOURS[ds.outcomes[k][order]])


def test_info_command_saves_the_picture_and_refuses_to_replace_it(reference, tmp_path):
    import matplotlib.image

    from afford.commands.data import info_command

    png = tmp_path / "info.png"
    summary = info_command(reference, png=png)
    assert summary["png"] == str(png) and summary["done"] == 10
    pixels = matplotlib.image.imread(png)
    # Not a blank canvas: the range images span many values, the strips are red and green.
    assert len(np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0)) > 50
    with pytest.raises(InputError, match="exists"):
        info_command(reference, png=png)


def test_an_unreachable_ray_address_fails_fast(tmp_path):
    pytest.importorskip("ray")
    started = time.monotonic()
    with pytest.raises(InputError, match="no Ray cluster there"):
        run_fake(tmp_path / "x.zarr", backend="ray", ray_address="127.0.0.1:1")
    assert time.monotonic() - started < 60


def _workers(pid: int) -> list[int]:
    """The pool's worker processes among ``pid``'s children (not multiprocessing's tracker)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"resource_tracker" not in cmdline:
                found.append(int(child))
    return found


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    return "zombie" not in status.lower()


def test_ctrl_c_stops_the_pool_at_once_and_resume_completes(reference, tmp_path):
    out = tmp_path / "interrupted.zarr"
    here = Path(__file__).parent
    # Python leaves SIGINT ignored when it starts with it ignored, as a background job of a
    # non-interactive shell does (`pytest ... &` in a CI script); this child would then sleep
    # through the signal and exit 0. Install the handler that an interactive run has.
    script = (
        "import signal; signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from _explore_fakes import slow_episode\n"
        "from afford.data import explore\n"
        f"explore(out=sys.argv[2], sampler='fake', episodes=30, seed=3, block_size=3, "
        f"workers=2, episode_fn=slow_episode, **{CONFIGS!r})\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", script, str(here), str(out)], stderr=subprocess.PIPE, text=True
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and child.poll() is None:
            if (out / "done" / "zarr.json").exists():
                if np.asarray(zarr.open_group(str(out), mode="r")["done"][:]).sum() >= 3:
                    break
            time.sleep(0.02)
        assert child.poll() is None, "the run ended before it could be interrupted"
        workers = _workers(child.pid)
        assert len(workers) == 2, workers
        os.kill(child.pid, signal.SIGINT)
        started = time.monotonic()
        _, stderr = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode != 0
    assert "continue with --resume" in stderr
    assert time.monotonic() - started < 10
    for pid in workers:
        assert not _alive(pid), f"worker {pid} outlived the run"
    done = open_dataset(out).done
    assert 3 <= done.sum() < 30
    summary = run_fake(out, resume=True, episodes=30)
    assert summary["done"] == 30
    full = tmp_path / "full.zarr"
    run_fake(full, episodes=30)
    assert_same_data(full, out)


def test_a_ctrl_c_whose_exception_is_swallowed_still_stops_the_run(reference, tmp_path):
    out = tmp_path / "swallowed.zarr"
    # The handler an interactive run has (pytest may run with SIGINT ignored, see above).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(ExplorationInterrupted, match="continue with --resume") as stopped:
            run_fake(out, episode_fn=swallowing_episode)
        assert stopped.value.path == str(out) and isinstance(stopped.value, KeyboardInterrupt)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    # Stopped right after episode 4, in block 1: only block 0 is done.
    assert open_dataset(out).done.tolist() == [True] * 3 + [False] * 7
    summary = run_fake(out, resume=True)
    assert summary["episodes_run"] == 7
    assert_same_data(reference, out)
