"""learn / evaluate / predict, as library functions and as CLI commands, end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _fake_episodes import N_FEATURES, learnable_episode
from _synthetic import planted_problem

from afford.cli import main
from afford.config import to_dict
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.learning import AffordanceModel, evaluate, learn, load_model, predict, save_model

perception = pytest.importorskip("afford.perception")
CONFIGS = {
    "robot": {"mass": 1},
    "scanner": {"max_range_m": 8.0},
    "sim": {"dt": 0.005},
    "features": {"grid": 5},
}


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
    result = learn(train, out, n_features=6, C=10.0, cv=3, n_iterations=100)
    return out, result


def test_learn_reports_cross_validated_accuracy_above_baseline(learned, datasets):
    out, result = learned
    assert out.is_file() and result["n_samples"] == 300 and not result["search"]
    for row in result["behaviours"]:
        assert row["accuracy"] > row["baseline"] + 0.05, row
        assert row["n_selected"] == 6
    model = load_model(out)
    from afford.data import open_dataset

    attrs = open_dataset(datasets[0]).attrs
    assert model.metadata_["training"]["dataset_id"] == attrs["dataset_id"]
    assert model.metadata_["robot"] == {"mass": 1}
    assert model.metadata_["behaviour_names"] == list(attrs["behaviour_names"])
    assert model.metadata_["cv"][0]["n_splits"] == 3
    json.dumps(result)


def test_evaluate_on_a_fresh_run(learned, datasets):
    out, _ = learned
    train, test = datasets
    result = evaluate(out, test)
    assert not result["same_as_training"] and result["n_samples"] == 150
    for row in result["behaviours"]:
        assert row["accuracy"] > row["baseline"], row
        assert sum(map(sum, row["confusion"])) == 150
    assert evaluate(out, train)["same_as_training"]


def test_learn_with_search_chooses_from_the_grid(datasets, tmp_path):
    train, _ = datasets
    result = learn(train, tmp_path / "searched.npz", search=True, cv=3, n_iterations=60)
    for row in result["behaviours"]:
        assert row["n_features"] in (20, 40, 80, 160, 320, 640)
        assert row["C"] in (1.0, 10.0, 100.0, 250.0, 500.0)
        assert row["accuracy"] > row["baseline"]
    grid = load_model(tmp_path / "searched.npz").metadata_["search"][0]["grid"]
    assert np.array(grid["mean_accuracy"]).shape == (6, 5)


def test_refusals(learned, datasets, tmp_path):
    out, _ = learned
    train, _ = datasets
    with pytest.raises(InputError, match="exists"):
        learn(train, out)
    with pytest.raises(InputError, match="--cv"):
        learn(train, tmp_path / "m.npz", cv=1)
    with pytest.raises(InputError, match="--iterations"):
        learn(train, tmp_path / "m.npz", n_iterations="many")
    with pytest.raises(InputError):
        learn(tmp_path / "absent.zarr", tmp_path / "m.npz")


def test_cli_learn_and_evaluate_json(datasets, tmp_path, capsys):
    train, test = datasets
    out = tmp_path / "cli.npz"
    code = main(
        [
            "learn",
            str(train),
            "--out",
            str(out),
            "--features",
            "5",
            "--C",
            "1",
            "--cv",
            "2",
            "--iterations",
            "50",
            "--json",
        ]
    )
    assert code == 0
    learned = json.loads(capsys.readouterr().out)
    assert learned["behaviours"][0]["n_selected"] == 5
    assert main(["evaluate", str(out), str(test), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    assert len(evaluated["behaviours"]) == 7
    assert main(["evaluate", str(out), str(test)]) == 0
    assert "balanced" in capsys.readouterr().out
    assert main(["learn", str(train), "--out", str(out)]) == 2  # exists


def image_model(tmp_path):
    """A model on the real 3900 features (random training data) with the real configs."""
    X, Y, _ = planted_problem(n_samples=200, n_features=3900, seed=31)
    model = AffordanceModel(n_features=40, C=1.0, n_iterations=50)
    model.fit(
        X, Y, feature_config=to_dict(perception.FeatureConfig()), scanner=to_dict(ScannerSpec())
    )
    path = tmp_path / "image_model.npz"
    save_model(model, path)
    return model, path


def range_image(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = np.linspace(0.8, 6.0, 360)[:, None]
    return (rows + 0.05 * rng.standard_normal((360, 360))).astype(np.float32)


def test_economy_prediction_equals_the_full_one(tmp_path):
    model, path = image_model(tmp_path)
    for seed in (0, 1):
        image = range_image(seed)
        full = perception.extract_features(image)[None, :]
        predicted, margins = model.predict_image(image, return_margins=True)
        assert np.array_equal(margins, model.decision_function(full)[0])
        assert np.array_equal(predicted, model.predict(full)[0])
        loaded = load_model(path)
        assert np.array_equal(loaded.predict_image(image, return_margins=True)[1], margins)


def test_predict_command_with_picture(tmp_path, capsys):
    model, path = image_model(tmp_path)
    image = range_image(2)
    np.save(tmp_path / "range.npy", image)
    result = predict(path, tmp_path / "range.npy", png=tmp_path / "view.png")
    assert (tmp_path / "view.png").stat().st_size > 1000
    margins = model.decision_function(perception.extract_features(image)[None, :])[0]
    assert [r["margin"] for r in result["behaviours"]] == margins.tolist()
    assert result["n_features_computed"] == model.union_features_.size
    assert main(["predict", str(path), str(tmp_path / "range.npy"), "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["behaviours"]) == 7
    (tmp_path / "bad.npy").write_bytes(b"nonsense")
    assert main(["predict", str(path), str(tmp_path / "bad.npy")]) == 2


def test_evaluate_refuses_incomparable_features(tmp_path, datasets):
    _, path = image_model(tmp_path)
    _, test = datasets
    with pytest.raises(InputError, match="3900"):
        evaluate(path, test)
    assert N_FEATURES != 3900


def test_cli_learn_defaults_are_the_library_defaults():
    # The CLI spells its defaults out (typer shows them in --help); they must not drift.
    import inspect

    from afford import cli
    from afford.learning.model import DEFAULT_C, DEFAULT_N_FEATURES, DEFAULT_SOLVER
    from afford.learning.relieff import DEFAULT_N_ITERATIONS

    params = inspect.signature(cli.learn).parameters
    assert params["features"].default == DEFAULT_N_FEATURES
    assert params["cost"].default == DEFAULT_C
    assert params["solver"].default == DEFAULT_SOLVER
    assert int(params["iterations"].default) == DEFAULT_N_ITERATIONS
