"""Each experiment's config (a frozen, validated dataclass per scale) gives exactly the ``sizes``
its runs have always recorded: the same keys in the same order, the same values, the same JSON.
Committed results.json files store them, their renders read them, and memoised work in the
cache is keyed by them, so a changed key or value would miss the cache."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from afford.errors import InputError
from afford.experiments.config import ExperimentConfig
from afford.experiments.context import SCALES, cache_key
from afford.experiments.registry import EXPERIMENTS

#: Every experiment's sizes per scale as its SIZES dicts gave them before they were configs.
RECORDED = json.loads(Path(__file__).with_name("recorded_sizes.json").read_text())
RUNS = Path(__file__).resolve().parents[2] / "reproduction" / "runs"


def _config(name: str, scale: str) -> ExperimentConfig:
    return EXPERIMENTS[name].load().SIZES[scale]


def test_every_experiment_has_recorded_sizes():
    assert set(RECORDED) == set(EXPERIMENTS)


@pytest.mark.parametrize("name", EXPERIMENTS)
@pytest.mark.parametrize("scale", SCALES)
def test_a_config_gives_the_recorded_sizes_key_order_included(name, scale):
    config = _config(name, scale)
    assert isinstance(config, ExperimentConfig) and dataclasses.is_dataclass(config)
    sizes = config.sizes()
    assert json.dumps(sizes) == json.dumps(RECORDED[name][scale])
    assert cache_key({"sizes": sizes}) == cache_key({"sizes": RECORDED[name][scale]})
    # Built again from its own sizes, a config is the same config (nothing is lost in JSON).
    assert type(config)(**sizes) == config


#: Config fields added after some committed runs were made: per experiment, the field and the
#: results key only a run made with it has (the active sides of ramps, gaps and boundary, issue 28).
ADDED_SINCE = {
    "ramps": {"active_round": "active"},
    "gaps": {"active_round": "active"},
    "boundary": {"active_round": "active", "active_n_relevant": "active"},
    "generalisation": {"active_round": "active"},
}


def test_the_committed_runs_recorded_the_configs_sizes():
    runs = sorted(RUNS.glob("seed-*/*/results.json"))
    assert runs
    for path in runs:
        results = json.loads(path.read_text())
        sizes = _config(results["experiment"], results["scale"]).sizes()
        for field, marker in ADDED_SINCE.get(results["experiment"], {}).items():
            if marker not in results:  # an earlier run: the field did not exist yet
                del sizes[field]
        assert json.dumps(results["sizes"]) == json.dumps(sizes), path


@pytest.mark.parametrize(
    "name, change, field",
    [
        ("clutter", {"episodes": 0}, "episodes"),
        ("clutter", {"cv": 1}, "cv"),
        ("clutter", {"C": "250"}, "C"),
        ("ramps", {"slope_max_deg": 95.0}, "slope_max_deg"),
        ("ramps", {"slope_step_deg": 50.0}, "slope_step_deg"),
        ("gaps", {"orientations_deg": ()}, "orientations_deg"),
        ("boundary", {"n_grid": (20, -1)}, "n_grid[1]"),
        ("bodies", {"bodies": ("taller", "wider")}, "bodies"),
        ("bodies", {"bodies": ("default", "huge")}, "bodies[1]"),
        ("objects", {"train_episodes": 50}, "train_episodes"),
        ("parameters", {"n_iterations": "some"}, "n_iterations"),
        ("rooms", {"situation_things": 9}, "situation_things"),
        ("generalisation", {"held_out_offset": -1}, "held_out_offset"),
    ],
)
def test_a_bad_value_is_an_input_error_naming_the_field(name, change, field):
    with pytest.raises(InputError) as caught:
        dataclasses.replace(_config(name, "quick"), **change)
    assert caught.value.field == field


def test_an_unknown_setting_is_refused():
    config = _config("clutter", "quick")
    with pytest.raises(InputError) as caught:
        type(config)(**config.sizes(), episodes_m=1.0)
    assert caught.value.field == "episodes_m"


def test_a_config_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        _config("clutter", "quick").episodes = 3  # type: ignore[misc]
