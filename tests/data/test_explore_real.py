"""The exploration on the real pipeline (scenes, MuJoCo episodes, features), on small runs.

One reference run of 6 clutter episodes (up to 3 objects, blocks of 2) through the CLI; every
other way of producing the same dataset (2 workers, a killed and resumed run, Ray) must give
identical arrays.
"""

from __future__ import annotations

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
from _compare import assert_same_arrays

from afford.cli import main
from afford.data import open_dataset
from afford.data.records import episode_seed, explore_episode
from afford.data.store import run_config_from_attrs

SMALL = [
    "--sampler",
    "clutter",
    "--episodes",
    "6",
    "--seed",
    "0",
    "--block-size",
    "2",
    "--param",
    "max_objects=3",
]


def explore_argv(out: Path, *extra: str) -> list[str]:
    """``afford explore`` of the small run into ``out``, one worker, in a fresh interpreter."""
    cli_args = ["explore", *SMALL, "--out", str(out), "--workers", "1", *extra]
    return [sys.executable, "-m", "afford.cli", *cli_args]


def assert_same_data(a: Path, b: Path) -> None:
    assert_same_arrays(a, b)
    assert open_dataset(a).attrs["dataset_id"] == open_dataset(b).attrs["dataset_id"]


def cli(capsys, *args: str) -> tuple[int, str]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out + captured.err


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("real") / "ref.zarr"
    stdout = subprocess.run(
        explore_argv(out, "--json"),
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout
    return out, json.loads(stdout)


def test_reference_summary(reference):
    out, summary = reference
    assert summary["episodes"] == 6 and summary["done"] == 6 and summary["episodes_run"] == 6
    assert set(summary["success_rate"]) == {f"turn{a:+d}" for a in range(-60, 61, 20)}
    ds = open_dataset(out)
    assert ds.done.all()
    # The rates are those of the stored outcomes, behaviour by behaviour.
    stored = ds.outcomes.mean(axis=0)
    assert [summary["success_rate"][name] for name in ds.behaviour_names] == stored.tolist()
    # The rate is the episodes run over the wall time. Both are reported to 3 decimals: the
    # rate within its own rounding (5e-4) plus what the wall time's (5e-4 s) moves it.
    rate = summary["episodes_run"] / summary["wall_time_s"]
    slack = 5e-4 + rate * 5e-4 / summary["wall_time_s"]
    assert summary["episodes_per_s"] == pytest.approx(rate, rel=0, abs=slack)
    assert ds.range_images.shape == (6, 360, 360) and ds.features.shape == (6, 3900)
    assert ds.effects.shape[:2] == (6, 7) and ds.effects.shape[2] == len(ds.effect_names)
    assert set(np.unique(ds.outcomes)) <= {0, 1}
    assert np.isfinite(ds.features).all()
    assert ds.attrs["params"]["max_objects"] == 3
    assert ds.attrs["scanner"]["max_range_m"] == 8.0
    assert ds.attrs["feature_config"]["grid_size"] == 5


def test_an_episode_is_rebuilt_exactly_from_its_index(reference):
    out, _ = reference
    ds = open_dataset(out)
    run = run_config_from_attrs(ds.attrs)
    record = explore_episode(3, run)
    np.testing.assert_array_equal(record.features, ds.features[3])
    np.testing.assert_array_equal(record.outcomes, ds.outcomes[3])
    np.testing.assert_array_equal(record.effects, ds.effects[3])
    np.testing.assert_array_equal(record.range_image, ds.range_images[3])
    assert record.scene_json == ds.scene_json(3)
    assert int(ds.episode_seed[3]) == episode_seed(0, 3)


def test_stored_range_images_reproduce_the_stored_features(reference):
    from afford.perception import extract_features

    ds = open_dataset(reference[0])
    configs = ds.configs()
    for k in (0, 5):
        again = extract_features(
            np.asarray(ds.range_images[k]),
            feature_config=configs["features"],
            scanner=configs["scanner"],
        )
        np.testing.assert_array_equal(again, ds.features[k])


def test_an_episode_is_rerun_from_its_stored_scene(reference):
    from afford.sim.episode import run_episode

    out, _ = reference
    ds = open_dataset(out)
    configs = ds.configs()
    result = run_episode(
        ds.scene(4),
        seed=int(ds.episode_seed[4]),
        robot=configs["robot"],
        scanner=configs["scanner"],
        sim=configs["sim"],
    )
    np.testing.assert_array_equal(result.success.astype(np.int8), ds.outcomes[4])
    assert len(ds.scenes) == 6 and ds.scenes[4].to_json() == ds.scene(4).to_json()


def test_two_workers_equal_one(reference, tmp_path, capsys):
    out = tmp_path / "two.zarr"
    code, text = cli(capsys, "explore", *SMALL, "--out", str(out), "--workers", "2", "--json")
    assert code == 0, text
    assert json.loads(text[: text.rindex("}") + 1])["workers"] == 2
    assert_same_data(reference[0], out)


def test_killed_run_resumed_equals_uninterrupted(reference, tmp_path, capsys):
    out = tmp_path / "killed.zarr"
    child = subprocess.Popen(
        explore_argv(out),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and child.poll() is None:
            if (out / "done" / "zarr.json").exists():
                if np.asarray(zarr.open_group(str(out), mode="r")["done"][:]).sum() >= 2:
                    break
            time.sleep(0.02)
        assert child.poll() is None, "the run ended before it could be killed"
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    done = open_dataset(out).done
    assert 2 <= done.sum() < 6
    code, text = cli(
        capsys, "explore", *SMALL, "--out", str(out), "--resume", "--workers", "1", "--json"
    )
    assert code == 0, text
    assert_same_data(reference[0], out)


def test_ctrl_c_on_two_workers_prints_one_line_and_resume_finishes(reference, tmp_path, capsys):
    """``afford explore --workers 2`` Ctrl-C'd as a terminal does it (SIGINT to the process
    group, workers included) after blocks were written: exit 130 and the interrupted line only
    (no traceback, no "leaked semaphore objects"); ``--resume`` then finishes it. Twice the
    reference's episodes, so that the run is still going when the signal comes; its first six
    are the reference's (episode k depends on the seed and k alone)."""
    out = tmp_path / "ctrl-c.zarr"
    twelve = [*SMALL[:3], "12", *SMALL[4:]]
    child = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "afford.cli",
            "explore",
            *twelve,
            "--out",
            str(out),
            "--workers",
            "2",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        # SIGINT with Python's handler, which a background job of a shell would not have.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and child.poll() is None:
            if (out / "done" / "zarr.json").exists():
                if np.asarray(zarr.open_group(str(out), mode="r")["done"][:]).sum() >= 2:
                    break
            time.sleep(0.02)
        assert child.poll() is None, "the run ended before it could be interrupted"
        os.killpg(child.pid, signal.SIGINT)
        _, stderr = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()
    assert child.returncode == 130, stderr
    assert stderr == f"interrupted: finished blocks are saved in {out}; continue with --resume\n"
    assert 2 <= open_dataset(out).done.sum() < 12
    code, text = cli(
        capsys, "explore", *twelve, "--out", str(out), "--resume", "--workers", "2", "--json"
    )
    assert code == 0, text
    resumed, first = open_dataset(out), open_dataset(reference[0])
    assert resumed.done.all()
    for name in ("range_images", "features", "outcomes", "effects", "episode_seed"):
        np.testing.assert_array_equal(
            np.asarray(getattr(resumed, name))[:6], np.asarray(getattr(first, name)), err_msg=name
        )


def test_ray_backend_with_two_workers_equals_local(reference, tmp_path, capsys):
    pytest.importorskip("ray")
    out = tmp_path / "ray.zarr"
    code, text = cli(
        capsys, "explore", *SMALL, "--out", str(out), "--backend", "ray", "--workers", "2", "--json"
    )
    assert code == 0, text
    assert_same_data(reference[0], out)


def test_an_empty_scene_succeeds_everywhere(tmp_path, capsys):
    out = tmp_path / "empty.zarr"
    code, text = cli(
        capsys,
        "explore",
        "--sampler",
        "clutter",
        "--episodes",
        "3",
        "--out",
        str(out),
        "--param",
        "max_objects=0",
        "--workers",
        "1",
        "--json",
    )
    assert code == 0, text
    ds = open_dataset(out)
    assert (ds.outcomes == 1).all()
    assert all(len(ds.scene(k).objects) == 0 for k in range(3))
    forward = ds.effects[:, :, ds.effect_names.index("forward_m")]
    assert (forward > 0.6).all()


def test_resume_with_a_changed_config_is_refused(reference, tmp_path, capsys):
    import shutil

    out = tmp_path / "copy.zarr"
    shutil.copytree(reference[0], out)
    changed = [a if a != "max_objects=3" else "max_objects=4" for a in SMALL]
    code, text = cli(capsys, "explore", *changed, "--out", str(out), "--resume")
    assert code == 2 and "refused" in text and "max_objects" in text
    code, text = cli(capsys, "explore", *SMALL, "--seed", "1", "--out", str(out), "--resume")
    assert code == 2 and "seed" in text
    assert_same_data(reference[0], out)


def test_cli_bad_input_exits_2(reference, tmp_path, capsys):
    out = str(tmp_path / "x.zarr")
    code, text = cli(capsys, "explore", "--sampler", "nope", "--episodes", "2", "--out", out)
    assert code == 2 and "sampler" in text
    code, text = cli(
        capsys,
        "explore",
        "--sampler",
        "clutter",
        "--episodes",
        "2",
        "--out",
        out,
        "--param",
        "max_objets=3",
    )
    assert code == 2 and "max_objets" in text
    code, text = cli(
        capsys, "explore", "--sampler", "clutter", "--episodes", "2", "--out", out,
        "--param", "max_objects=x",
    )  # fmt: skip
    assert code == 2 and "--param max_objects" in text and len(text.strip().splitlines()) == 1
    code, text = cli(capsys, "explore", *SMALL, "--out", str(reference[0]))
    assert code == 2 and "--overwrite" in text
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "keep.txt").write_text("keep")
    code, text = cli(capsys, "explore", *SMALL, "--out", str(tmp_path / "foreign"), "--overwrite")
    assert code == 2 and "not an afford dataset" in text
    assert (tmp_path / "foreign" / "keep.txt").exists()
    code, text = cli(capsys, "info", str(tmp_path / "foreign"))
    assert code == 2 and "not an afford dataset" in text
    assert not Path(out).exists()


def test_info_and_xarray_on_a_real_dataset(reference, tmp_path, capsys):
    out, _ = reference
    png = tmp_path / "info.png"
    code, text = cli(capsys, "info", str(out), "--json", "--png", str(png))
    assert code == 0, text
    summary = json.loads(text)
    assert summary["done"] == 6 and summary["png"] == str(png)
    ds = open_dataset(out)
    for i, name in enumerate(ds.behaviour_names):
        assert summary["class_balance"][name]["success"] == int(ds.outcomes[:, i].sum())
    import matplotlib.image

    pixels = matplotlib.image.imread(png)
    assert len(np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0)) > 50
    # The text form says the same.
    code, text = cli(capsys, "info", str(out))
    assert code == 0 and "6/6 done" in text and summary["dataset_id"] in text
    xarray = pytest.importorskip("xarray")
    ds = xarray.open_zarr(str(out), consolidated=False)
    assert ds.sizes["episode"] == 6 and ds.sizes["feature"] == 3900
    np.testing.assert_array_equal(ds["features"].values, open_dataset(out).features)


def test_the_run_of_020s_fixture_gives_020s_dataset(tmp_path, capsys):
    """The dataset afford 0.2.0 wrote (tests/fixtures/v020) comes out again, bit for bit."""
    v020 = Path(__file__).parents[1] / "fixtures" / "v020" / "clutter4.zarr"
    out = tmp_path / "again.zarr"
    code, text = cli(
        capsys, "explore", "--sampler", "clutter", "--episodes", "4", "--seed", "3",
        "--block-size", "2", "--out", str(out), "--workers", "1", "--json",
    )  # fmt: skip
    assert code == 0, text
    assert_same_arrays(v020, out)
    before, after = dict(open_dataset(v020).attrs), dict(open_dataset(out).attrs)
    for changing in ("created", "versions"):
        before.pop(changing), after.pop(changing)
    assert after == before  # dataset_id, configs, sampler parameters, names
