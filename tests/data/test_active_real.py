"""Active exploration on the real pipeline (scenes, MuJoCo episodes, features), at tiny scale.

One reference run through the CLI: 10 clutter episodes (up to 3 objects) in rounds of 4 (the
last of 2), a pool of 8, blocks of 2, seed 0 (its first round has both outcomes for some
behaviours; its third refits the SVMs on the second's features). Every other
way of producing it (2 workers, resumed after a kill or a Ctrl-C) must give identical arrays,
those of its own ``active/`` group included; its episodes must be ordinary episodes of their
seeds, and each block must have kept its most uncertain candidates.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import zarr

from afford.cli import main
from afford.data import explore, open_dataset
from afford.data.active import ActiveSettings, candidate_seed, read_round_model, relearn
from afford.data.interrupts import ExplorationInterrupted
from afford.data.selection import choose
from afford.data.store import run_config_from_attrs

SMALL = ["--sampler", "clutter", "--episodes", "10", "--seed", "0", "--param", "max_objects=3"]
ACTIVE = ["--strategy", "active", "--round", "4", "--pool", "8", "--block-size", "2"]
OPTIONS = dict(
    sampler="clutter",
    episodes=10,
    seed=0,
    params={"max_objects": 3},
    strategy="active",
    round_size=4,
    pool=8,
    block_size=2,
)


def all_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of the dataset, those of its groups too, read with plain zarr."""
    found = {}

    def walk(group, prefix=""):
        for name, array in group.arrays():
            found[prefix + name] = np.asarray(array[:])
        for name, child in group.groups():
            walk(child, f"{prefix}{name}/")

    walk(zarr.open_group(str(path), mode="r"))
    return found


def assert_same_dataset(a: Path, b: Path) -> None:
    left, right = all_arrays(a), all_arrays(b)
    assert sorted(left) == sorted(right)
    for name, value in left.items():
        if value.dtype.kind in "OTU":
            assert (value == right[name]).all(), name
        else:
            np.testing.assert_array_equal(value, right[name], err_msg=name)
    assert open_dataset(a).attrs["dataset_id"] == open_dataset(b).attrs["dataset_id"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("active") / "ref.zarr"
    code = main(["explore", *SMALL, *ACTIVE, "--out", str(out), "--workers", "1", "--json"])
    assert code == 0
    return out, open_dataset(out).attrs


def test_the_run_records_its_strategy_and_rounds(reference, capsys):
    out, attrs = reference
    exploration = attrs["exploration"]
    assert exploration["strategy"] == "active"
    assert (exploration["round"], exploration["pool"], exploration["block_size"]) == (4, 8, 2)
    rounds = open_dataset(out).rounds()
    assert rounds["fitted"].tolist() == [False, True, True]
    assert rounds["trained_on"].tolist() == [0, 4, 8]
    # Round 2 keeps round 1's features where it had a model; ReliefF runs for the behaviours
    # that only now have both outcomes.
    had = rounds["selected"][1, :, 0] >= 0
    assert had.any() and not rounds["reselected"][2][had].any()
    assert (rounds["selected"][2][had] == rounds["selected"][1][had]).all()
    assert (rounds["reselected"][2] == (~had & (rounds["selected"][2, :, 0] >= 0))).all()
    assert (rounds["candidate"][:4] == -1).all() and np.isnan(rounds["uncertainty"][:4]).all()
    assert (rounds["candidate"][4:] >= 0).all() and np.isfinite(rounds["uncertainty"][4:]).all()
    assert main(["info", str(out), "--json", "--verify"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["exploration"]["strategy"] == "active" and info["exploration"]["rounds"] == 3
    assert info["integrity"]["chunks_read"] > 0


def test_two_workers_equal_one(reference, tmp_path):
    out, _ = reference
    other = tmp_path / "two.zarr"
    explore(out=other, workers=2, **OPTIONS)
    assert_same_dataset(out, other)


def test_its_first_round_is_a_random_runs_start(reference, tmp_path):
    out, _ = reference
    plain = tmp_path / "random.zarr"
    random = {k: v for k, v in OPTIONS.items() if k not in ("strategy", "round_size", "pool")}
    explore(out=plain, workers=1, **{**random, "episodes": 4})
    mine, theirs = all_arrays(out), all_arrays(plain)
    for name in ("range_images", "features", "outcomes", "effects", "episode_seed", "scenes"):
        assert (mine[name][:4] == theirs[name]).all(), name


#: The random run of OPTIONS' episodes, in blocks of 3 (the active run's are of 2).
RANDOM = {k: v for k, v in OPTIONS.items() if k not in ("strategy", "round_size", "pool")}


@pytest.fixture(scope="module")
def donor(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("donor") / "random.zarr"
    explore(out=out, workers=1, **{**RANDOM, "episodes": 5, "block_size": 3})
    return out


def test_the_first_round_copied_from_a_random_run_is_the_same_dataset(reference, donor, tmp_path):
    out, _ = reference
    copied = tmp_path / "copied.zarr"
    argv = ["explore", *SMALL, *ACTIVE, "--out", str(copied), "--workers", "2", "--json"]
    assert main([*argv, "--first-round-from", str(donor)]) == 0
    assert_same_dataset(out, copied)
    # The episodes are the donor's, read rather than run: one of its features altered shows.
    altered = tmp_path / "altered.zarr"
    shutil.copytree(donor, altered)
    features = zarr.open_group(str(altered), mode="r+")["features"]
    features[1, 0] = -1.0
    summary = explore(
        out=tmp_path / "from-altered.zarr", workers=1, first_round_from=altered, **OPTIONS
    )
    assert summary["first_round_from"] == str(altered)
    assert open_dataset(tmp_path / "from-altered.zarr").features[1, 0] == -1.0


@pytest.mark.parametrize(
    "change, why",
    [
        ({"seed": 1}, "was explored with another seed (--seed)"),
        ({"params": {"max_objects": 2}}, "another sampler parameters (--param)"),
        ({"episodes": 3}, "does not hold the first round's 4 episodes"),
    ],
)
def test_a_donor_of_other_episodes_is_refused_and_nothing_written(tmp_path, capsys, change, why):
    other = tmp_path / "other.zarr"
    explore(out=other, workers=1, **{**RANDOM, "episodes": 4, **change})
    out = tmp_path / "active.zarr"
    argv = ["explore", *SMALL, *ACTIVE, "--out", str(out), "--first-round-from", str(other)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --first-round-from:") and why in err, err
    assert len(err.splitlines()) == 1 and not out.exists()


def test_a_donor_must_be_random_and_the_run_active(reference, donor, tmp_path, capsys):
    out, _ = reference
    target = tmp_path / "x.zarr"
    for argv, why in (
        ([*SMALL, "--first-round-from", str(donor)], "needs --strategy active"),
        ([*SMALL, *ACTIVE, "--first-round-from", str(out)], "is an active run"),
        ([*SMALL, *ACTIVE, "--first-round-from", str(tmp_path)], "is not an afford dataset"),
    ):
        assert main(["explore", *argv, "--out", str(target)]) == 2
        err = capsys.readouterr().err.strip()
        assert "--first-round-from" in err and why in err and len(err.splitlines()) == 1, err
        assert not target.exists()


def test_its_episodes_are_ordinary_episodes_of_their_candidate_seeds(reference):
    from afford.perception import extract_features
    from afford.sim.episode import run_episode
    from afford.sim.samplers import sample_scene

    out, _ = reference
    ds = open_dataset(out)
    rounds, configs = ds.rounds(), ds.configs()
    for k in range(4, 10):
        seed = int(ds.episode_seed[k])
        assert seed == candidate_seed(0, k // 4, int(rounds["candidate"][k]))
        scene = sample_scene("clutter", seed=seed, params=ds.attrs["params"])
        assert scene.to_json() == ds.scene_json(k)
        result = run_episode(
            scene, seed=seed, robot=configs["robot"], scanner=configs["scanner"], sim=configs["sim"]
        )
        assert (result.success.astype(np.int8) == ds.outcomes[k]).all()
        np.testing.assert_array_equal(result.range_image, ds.range_images[k])
        features = extract_features(
            ds.range_images[k], feature_config=configs["features"], scanner=configs["scanner"]
        )
        np.testing.assert_array_equal(features, ds.features[k])


def test_each_block_kept_its_most_uncertain_candidates(reference):
    from afford.data.active import block_candidates
    from afford.data.records import scan_scene

    out, attrs = reference
    ds = open_dataset(out)
    run = run_config_from_attrs(attrs)
    settings = ActiveSettings.from_attrs(attrs["exploration"])
    rounds = ds.rounds()
    for block in (2, 3, 4):
        r, candidates = block_candidates(settings, run, block)
        model = read_round_model(ds.group, r)
        # The stored model is what relearning on the stored earlier rounds gives.
        refit = relearn(ds.group, run, settings, r)
        for stored, again in zip(model.behaviours, refit.behaviours, strict=True):
            assert (stored is None) == (again is None)
            if stored is not None:
                np.testing.assert_array_equal(stored.selected, again.selected)
                np.testing.assert_array_equal(stored.coef, again.coef)
        np.testing.assert_array_equal(model.margin_scale, refit.margin_scale)
        scanned = [scan_scene(candidate_seed(0, r, j), run) for j in candidates]
        scores = model.uncertainty(np.stack([s.features for s in scanned]))
        kept = [candidates[i] for i in choose(scores, 2)]
        episodes = slice(2 * block, 2 * block + 2)
        assert rounds["candidate"][episodes].tolist() == kept
        np.testing.assert_array_equal(
            rounds["uncertainty"][episodes], scores[[candidates.index(j) for j in kept]]
        )


def _forget(path: Path, episodes: slice, rounds: list[int]) -> None:
    """Make ``path`` look killed: episodes not done (their chunks scribbled), models unfitted."""
    group = zarr.open_group(str(path), mode="r+")
    group["done"][episodes] = False
    group["range_images"][episodes] = np.float32(1.5)
    group["active/candidate"][episodes] = 99
    for r in rounds:
        group["active/fitted"][r] = False
        group["active/coef"][r] = 0.0


@pytest.mark.parametrize(
    ("episodes", "rounds"),
    [(slice(8, 10), []), (slice(8, 10), [2]), (slice(6, 10), [2]), (slice(4, 10), [1, 2])],
)
def test_a_killed_run_resumes_to_the_uninterrupted_one(reference, tmp_path, episodes, rounds):
    out, _ = reference
    copy = tmp_path / "killed.zarr"
    shutil.copytree(out, copy)
    _forget(copy, episodes, rounds)
    summary = explore(out=copy, workers=1, resume=True, **OPTIONS)
    assert summary["resumed"] and summary["episodes_run"] == episodes.stop - episodes.start
    assert_same_dataset(out, copy)


def test_a_ctrl_c_then_resume_gives_the_same_dataset(reference, tmp_path):
    out, _ = reference
    copy = tmp_path / "stopped.zarr"

    def stop_at_five(done: int, total: int, message: str) -> None:
        if done == 5:
            raise KeyboardInterrupt

    with pytest.raises(ExplorationInterrupted):
        explore(out=copy, workers=1, progress=stop_at_five, **OPTIONS)
    assert int(open_dataset(copy).done.sum()) == 4
    explore(out=copy, workers=1, resume=True, **OPTIONS)
    assert_same_dataset(out, copy)


def test_learn_reads_an_active_dataset(reference, tmp_path):
    out, _ = reference
    model = tmp_path / "model.npz"
    assert main(["learn", str(out), "--out", str(model), "--features", "20"]) == 0
    assert model.is_file()


def test_a_first_round_of_one_outcome_takes_the_pool_in_order(tmp_path):
    out = tmp_path / "empty.zarr"
    options = {**OPTIONS, "episodes": 4, "round_size": 2, "pool": 4, "params": {"max_objects": 0}}
    explore(out=out, workers=1, **options)
    ds = open_dataset(out)
    assert (ds.outcomes == 1).all()
    rounds = ds.rounds()
    # Nothing to score by: each block keeps the first of its candidates (a random draw).
    assert rounds["candidate"].tolist() == [-1, -1, 0, 1]
    assert (rounds["uncertainty"][2:] == np.inf).all() and rounds["fitted"][1]
    assert (rounds["selected"][1] == -1).all() and not read_round_model(ds.group, 1).scored


def test_active_with_a_lidar(tmp_path, capsys):
    out = tmp_path / "lidar.zarr"
    argv = ["explore", "--sampler", "clutter", "--episodes", "4", "--param", "max_objects=3"]
    argv += ["--strategy", "active", "--round", "2", "--pool", "4", "--block-size", "2"]
    assert main([*argv, "--sensor", "vlp16", "--out", str(out), "--workers", "1"]) == 0
    ds = open_dataset(out)
    assert ds.done.all() and ds.attrs["scanner"]["kind"] == "lidar"
    assert ds.features.shape == (4, 3900) and (ds.rounds()["candidate"][2:] >= 0).all()


def test_ray_equals_the_local_pool(reference, tmp_path):
    pytest.importorskip("ray")
    out, _ = reference
    other = tmp_path / "ray.zarr"
    explore(out=other, workers=2, backend="ray", **OPTIONS)
    assert_same_dataset(out, other)
