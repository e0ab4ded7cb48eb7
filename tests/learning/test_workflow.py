"""learn / evaluate / predict: on arrays, as commands on files, and as the CLI, end to end."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _fake_episodes import N_FEATURES, learnable_episode
from _synthetic import planted_problem

from afford import perception
from afford.cli import main
from afford.commands.learning import evaluate_command, learn_command, predict_command
from afford.errors import InputError
from afford.geometry import ScannerSpec, downscale
from afford.io.models import read_model, save_model
from afford.learning import AffordanceModel, LearningConfig, learn
from afford.learning.plot import prediction_figure
from afford.validation import to_dict

CONFIGS = {
    "robot": {"total_mass_kg": 30.0},
    "scanner": {"max_range_m": 8.0},
    "sim": {"dt": 0.005},
    "features": {"grid_size": 5},
}
SMALL = LearningConfig(n_relevant=6, C=10.0, n_iterations=100)


def fake_dataset(out, *, episodes: int, seed: int):
    from afford.data import explore

    explore(
        out=out,
        sampler="fake",
        episodes=episodes,
        seed=seed,
        block_size=50,
        workers=1,
        episode_fn=learnable_episode,
        **CONFIGS,
    )
    return out


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("datasets")
    return (
        fake_dataset(root / "train.zarr", episodes=300, seed=1),
        fake_dataset(root / "test.zarr", episodes=150, seed=2),
    )


@pytest.fixture(scope="module")
def learned(datasets, tmp_path_factory):
    train, _ = datasets
    out = tmp_path_factory.mktemp("model") / "model.npz"
    return out, learn_command(train, out, config=SMALL, cv=3)


def test_learn_on_arrays_returns_the_model_and_its_provenance():
    X, Y, _ = planted_problem(n_samples=200, n_features=30, seed=4)
    result = learn(X, Y[:, :3], config=SMALL, cv=3, dataset_id="d1", names=["a", "b", "c"])
    assert [row["name"] for row in result.behaviours] == ["a", "b", "c"]
    assert result.provenance["training"] == {
        "dataset_id": "d1",
        "n_samples": 200,
        "class_counts": result.model.class_counts_.tolist(),
    }
    for b, row in enumerate(result.behaviours):
        assert row["accuracy"] > row["baseline"] + 0.05, row
        assert result.provenance["cv"][b]["accuracy"] == row["accuracy"]
    alone = AffordanceModel(SMALL).fit(X, Y[:, :3])
    np.testing.assert_array_equal(result.model.decision_function(X), alone.decision_function(X))


def test_learn_reports_cross_validated_accuracy_above_baseline(learned, datasets):
    out, result = learned
    assert out.is_file() and result["n_samples"] == 300 and not result["search"]
    for row in result["behaviours"]:
        assert row["accuracy"] > row["baseline"] + 0.05, row
        assert row["n_selected"] == 6 and row["n_features"] == 6
    saved = read_model(out)
    from afford.io.datasets import open_dataset

    attrs = open_dataset(datasets[0]).attrs
    assert saved.provenance["training"]["dataset_id"] == attrs["dataset_id"]
    assert saved.provenance["robot"] == {"total_mass_kg": 30.0}
    assert saved.provenance["behaviour_names"] == list(attrs["behaviour_names"])
    assert saved.provenance["cv"][0]["n_splits"] == 3
    assert saved.model.behaviour_configs_ == (SMALL,) * 7
    json.dumps(result)


def test_evaluate_on_a_fresh_run(learned, datasets):
    out, _ = learned
    train, test = datasets
    result = evaluate_command(out, test)
    assert not result["same_as_training"] and result["n_samples"] == 150
    for row in result["behaviours"]:
        assert row["accuracy"] > row["baseline"], row
        assert sum(map(sum, row["confusion"])) == 150
    assert evaluate_command(out, train)["same_as_training"]


def test_learn_with_search_chooses_from_the_grid(datasets, tmp_path):
    train, _ = datasets
    config = LearningConfig(n_iterations=60)
    result = learn_command(train, tmp_path / "searched.npz", config=config, search=True, cv=3)
    saved = read_model(tmp_path / "searched.npz")
    for b, row in enumerate(result["behaviours"]):
        assert row["n_features"] in (20, 40, 80, 160, 320, 640)
        assert row["C"] in (1.0, 10.0, 100.0, 250.0, 500.0)
        assert row["accuracy"] > row["baseline"]
        used = saved.model.behaviour_configs_[b]
        assert (used.n_relevant, used.C) == (row["n_features"], row["C"])
    grid = saved.provenance["search"][0]["grid"]
    assert np.array(grid["mean_accuracy"]).shape == (6, 5)


def test_refusals(learned, datasets, tmp_path):
    out, _ = learned
    train, _ = datasets
    with pytest.raises(InputError, match="exists"):
        learn_command(train, out)
    with pytest.raises(InputError, match="--cv"):
        learn_command(train, tmp_path / "m.npz", cv=1)
    with pytest.raises(InputError):
        learn_command(tmp_path / "absent.zarr", tmp_path / "m.npz")
    assert not (tmp_path / "m.npz").exists()


def test_cli_learn_and_evaluate(datasets, tmp_path, capsys):
    train, test = datasets
    out = tmp_path / "cli.npz"
    flags = ["--features", "5", "--C", "1", "--cv", "2", "--iterations", "50", "--seed", "3"]
    assert main(["learn", str(train), "--out", str(out), *flags, "--json"]) == 0
    learned = json.loads(capsys.readouterr().out)
    assert [row["n_selected"] for row in learned["behaviours"]] == [5] * 7
    expected = LearningConfig(n_relevant=5, C=1.0, n_iterations=50, random_state=3)
    assert read_model(out).model.behaviour_configs_ == (expected,) * 7
    assert main(["evaluate", str(out), str(test), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    assert evaluated["behaviours"] == evaluate_command(out, test)["behaviours"]
    assert main(["evaluate", str(out), str(test)]) == 0
    assert "balanced" in capsys.readouterr().out
    assert main(["learn", str(train), "--out", str(out)]) == 2  # exists
    for bad in (["--iterations", "many"], ["--features", "0"], ["--solver", "sgd"]):
        assert main(["learn", str(train), "--out", str(tmp_path / "x.npz"), *bad]) == 2
        assert bad[0] in capsys.readouterr().err


@pytest.fixture(scope="module")
def image_model(tmp_path_factory):
    """A model on the real 3900 features (random training data) with the real configs."""
    X, Y, _ = planted_problem(n_samples=200, n_features=3900, seed=31)
    model = AffordanceModel(
        LearningConfig(n_relevant=40, C=1.0, n_iterations=50),
        feature_config=to_dict(perception.FeatureConfig()),
        scanner=to_dict(ScannerSpec()),
    ).fit(X, Y)
    path = tmp_path_factory.mktemp("image") / "image_model.npz"
    save_model(model, path)
    return model, path


def range_image(seed: int = 0, shape: tuple[int, int] = (360, 360)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = np.linspace(0.8, 6.0, shape[0])[:, None]
    return (rows + 0.05 * rng.standard_normal(shape)).astype(np.float32)


def test_economy_prediction_equals_the_full_one(image_model):
    model, path = image_model
    loaded = read_model(path).model
    for seed in (0, 1):
        image = range_image(seed)
        full = perception.extract_features(image)[None, :]
        predicted, margins = model.predict_image(image, return_margins=True)
        assert np.array_equal(margins, model.decision_function(full)[0])
        assert np.array_equal(predicted, model.predict(full)[0] == 1)
        assert np.array_equal(loaded.predict_image(image, return_margins=True)[1], margins)


def test_predict_command_and_cli(image_model, tmp_path, capsys):
    model, path = image_model
    image = range_image(2)
    np.save(tmp_path / "range.npy", image)
    result = predict_command(path, tmp_path / "range.npy")
    margins = model.decision_function(perception.extract_features(image)[None, :])[0]
    assert [r["margin"] for r in result["behaviours"]] == margins.tolist()
    assert [r["afforded"] for r in result["behaviours"]] == (margins > 0).tolist()
    assert result["n_features_computed"] == model.union_features_.size
    assert main(["predict", str(path), str(tmp_path / "range.npy"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["behaviours"] == result["behaviours"]
    (tmp_path / "bad.npy").write_bytes(b"nonsense")
    assert main(["predict", str(path), str(tmp_path / "bad.npy")]) == 2


def test_predict_takes_a_raw_scan_as_its_downscaled_image(image_model, tmp_path, capsys):
    _, path = image_model
    raw = range_image(3, shape=(720, 720))
    np.save(tmp_path / "raw720.npy", raw)
    np.save(tmp_path / "small.npy", downscale(raw, ScannerSpec()))
    outputs = []
    for name in ("raw720.npy", "small.npy"):
        assert main(["predict", str(path), str(tmp_path / name), "--json"]) == 0
        outputs.append(json.loads(capsys.readouterr().out)["behaviours"])
    assert outputs[0] == outputs[1]


def test_the_picture_marks_each_heading_in_its_colour():
    image = range_image(4)
    rows = [{"rotation_deg": float(a), "afforded": a >= 0} for a in (-60, -40, -20, 0, 20, 40, 60)]
    axis = prediction_figure(image, rows).axes[0]
    lines = axis.get_lines()
    assert [line.get_color() for line in lines] == ["red"] * 3 + ["limegreen"] * 4
    columns = [line.get_xdata()[0] for line in lines]
    # Left turns (positive) look left in the image (smaller columns); straight ahead mid-image.
    assert np.all(np.diff(columns) < 0)
    assert abs(columns[3] - 179.5) < 2


def test_predict_png_leaves_the_backend_and_imports_no_pyplot(image_model, tmp_path):
    """Bug 2: 0.2.0 switched the process's backend to Agg and imported pyplot."""
    _, path = image_model
    np.save(tmp_path / "range.npy", range_image(5))
    png = tmp_path / "view.png"
    code = f"""
import sys, matplotlib
matplotlib.use("pdf")
from afford.commands.learning import predict_command
predict_command({str(path)!r}, {str(tmp_path / "range.npy")!r}, png={str(png)!r})
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["pdf", "False"]
    from matplotlib.image import imread

    pixels = imread(png)
    assert pixels.shape[0] > 300 and np.ptp(pixels[..., :3]) > 0.5  # not a blank picture


def test_evaluate_refuses_incomparable_features(image_model, datasets):
    _, path = image_model
    _, test = datasets
    with pytest.raises(InputError, match=f"has {N_FEATURES} features.*expects 3900"):
        evaluate_command(path, test)


def test_cli_learn_defaults_are_the_library_defaults():
    # The CLI spells its defaults out (typer shows them in --help); they must not drift.
    import inspect

    from afford import cli

    (learn,) = [c.callback for c in cli.app.registered_commands if c.name == "learn"]
    params = inspect.signature(learn).parameters
    default = LearningConfig()
    assert params["features"].default == default.n_relevant
    assert params["cost"].default == default.C
    assert params["solver"].default == default.solver
    assert int(params["iterations"].default) == default.n_iterations
    assert params["seed"].default == default.random_state


def test_prediction_figure_draws_unknown_behaviours_grey_and_uncovered_pixels_blank():
    import matplotlib.colors as mcolors

    from afford.learning.plot import prediction_figure

    image = np.full((360, 360), 3.0, np.float32)
    coverage = np.zeros((360, 360), dtype=bool)
    coverage[:, 120:240] = True
    rows = [
        {"rotation_deg": -20.0, "afforded": False},
        {"rotation_deg": 0.0, "afforded": True},
        {"rotation_deg": 20.0, "afforded": None},
    ]
    axis = prediction_figure(image, rows, coverage=coverage).axes[0]
    colours = [mcolors.to_hex(line.get_color()) for line in axis.lines]
    assert colours == [mcolors.to_hex(c) for c in ("red", "limegreen", "0.6")]
    shown = axis.images[0].get_array()
    assert np.ma.is_masked(shown) and shown.mask[:, :120].all() and not shown.mask[:, 120:240].any()


def test_predict_with_a_coverage_answers_unknown_where_the_sensor_did_not_see():
    from afford.io.models import load_model
    from afford.learning.workflow import predict

    model = load_model(Path(__file__).parents[1] / "fixtures" / "v020" / "model20.npz")
    image = np.full((360, 360), 3.0, np.float32)
    everything = predict(model, image)["behaviours"]
    seen_all = predict(model, image, coverage=np.ones((360, 360), bool))["behaviours"]
    assert seen_all == everything
    rows = predict(model, image, coverage=np.zeros((360, 360), bool))["behaviours"]
    assert all(r["afforded"] is None and r["margin"] is None for r in rows)
    known = model.known_behaviours(np.zeros((360, 360), bool))
    assert not np.any(known)
