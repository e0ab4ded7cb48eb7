"""Stated physical bounds of scene objects and sampler parameters (issue 10, cause 4).

Finite but absurd values are refused by name with the bound; every scene the samplers draw by
default, the 0.2.0 reference scenes and the 0.2.0 scene files still pass.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from afford.cli import main
from afford.errors import InputError
from afford.io.scenes import load_scene
from afford.sim import SAMPLERS, sample_scene
from afford.sim.samplers import resolve_params
from afford.sim.samplers.params import MAX_TRIES, SAMPLING_HALF_M
from afford.sim.scene import (
    MAX_JSON_DEPTH,
    MAX_OBJECTS,
    Box,
    Chair,
    Cylinder,
    Gap,
    HangingBox,
    Ramp,
    Scene,
    Sphere,
    Table,
)

TESTS = Path(__file__).parents[1]
REFERENCE = TESTS / "sim" / "reference" / "behaviours_v020.json"
SCENE_FIXTURES = sorted((TESTS / "io" / "fixtures").glob("*_v020.json"))


# -- what is accepted ------------------------------------------------------------------------


@pytest.mark.parametrize("sampler", sorted(SAMPLERS))
def test_every_default_scene_of_300_seeds_passes_the_bounds(sampler):
    for seed in range(300):
        scene = sample_scene(sampler, seed=seed)
        # Built again from its plain data, so every bound is checked on the values themselves.
        assert Scene.from_dict(scene.to_dict()) == scene


def test_the_reference_scenes_and_scene_files_of_020_pass_the_bounds():
    cases = json.loads(REFERENCE.read_text())["cases"]
    assert len(cases) > 10
    for case in cases:
        Scene.from_dict(case["scene"])
    assert SCENE_FIXTURES
    for path in SCENE_FIXTURES:
        assert load_scene(path).objects


#: Every bounded sampler parameter at its most extreme allowed value.
EXTREMES = {
    "clutter": {
        "min_objects": 3,
        "max_objects": 3,
        "x_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "y_range_m": (-SAMPLING_HALF_M, -SAMPLING_HALF_M),
        "keep_clear_x_m": -SAMPLING_HALF_M,
        "box_side_range_m": (10.0, 10.0),
        "box_height_range_m": (10.0, 10.0),
        "sphere_radius_range_m": (10.0, 10.0),
        "cylinder_radius_range_m": (10.0, 10.0),
        "cylinder_height_range_m": (10.0, 10.0),
        "lying_radius_range_m": (10.0, 10.0),
        "lying_length_range_m": (10.0, 10.0),
        "max_tries_per_object": 3,
    },
    "hanging": {
        "min_objects": 3,
        "max_objects": 3,
        "side_range_m": (10.0, 10.0),
        "x_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "y_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "z_range_m": (5.0, 5.0),
    },
    "ramp": {
        "near_edge_x_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "y_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "yaw_range_deg": (45.0, 45.0),
        "width_range_m": (10.0, 10.0),
        "length_range_m": (10.0, 10.0),
        "slope_range_deg": (26.5, 26.5),
    },
    "gap": {
        "distance_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "width_range_m": (10.0, 10.0),
        "depth_range_m": (5.0, 5.0),
        "yaw_range_deg": (45.0, 45.0),
        "robot_half_length_m": 2.5,
        "robot_half_width_m": 2.5,
    },
    "furniture": {
        "types": ("wooden_table",),
        "x_range_m": (SAMPLING_HALF_M, SAMPLING_HALF_M),
        "y_range_m": (-SAMPLING_HALF_M, -SAMPLING_HALF_M),
        "keep_clear_x_m": SAMPLING_HALF_M,
        "yaw_range_deg": (45.0, 45.0),
        "wooden_height_range_m": (5.0, 5.0),
        "wooden_top_side_range_m": (10.0, 10.0),
        "max_tries": 2,
    },
}


@pytest.mark.parametrize("sampler", sorted(EXTREMES))
def test_parameters_at_their_bounds_draw_scenes_within_the_objects_bounds(sampler):
    """A sampler's bounds are tight enough that it never draws an object the scene refuses."""
    for seed in range(5):
        scene = sample_scene(sampler, seed=seed, params=EXTREMES[sampler])
        assert scene.objects
        assert Scene.from_dict(scene.to_dict()) == scene


# -- what is refused -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "build, field, bound",
    [
        (lambda: Box(center=(1.0, 0.0), size=(1e308, 1.0, 1.0)), "size[0]", "<= 10.0"),
        (lambda: Box(center=(1.0, 0.0), size=(1, 1, 1), mass_kg=1e-300), "mass_kg", ">= 0.001"),
        (lambda: Box(center=(1.0, 0.0), size=(1, 1, 1), mass_kg=1e5), "mass_kg", "<= 10000.0"),
        (lambda: Sphere(center=(51.0, 0.0), radius=0.1), "center[0]", "<= 50.0"),
        (lambda: Sphere(center=(0.0, -1e300), radius=0.1), "center[1]", ">= -50.0"),
        (lambda: Sphere(center=(1.0, 0.0), radius=11.0), "radius", "<= 10.0"),
        (lambda: Cylinder(center=(1.0, 0.0), radius=0.1, length=1e9), "length", "<= 10.0"),
        (lambda: Gap(center=(1.0, 0.0), width=1e6, depth=0.3), "width", "<= 10.0"),
        (lambda: Gap(center=(1.0, 0.0), width=0.2, depth=6.0), "depth", "<= 5.0"),
        (lambda: HangingBox(center=(1.0, 0.0, 6.0), size=(1, 1, 1)), "center[2]", "<= 5.0"),
        (lambda: Ramp(center=(1, 0), width=1, length=10, slope_deg=80), "slope_deg", "<= 5.0 m"),
        (lambda: Table(center=(1.0, 0.0), height=6.0, top_size=(1, 1)), "height", "<= 5.0"),
        (lambda: Table(center=(1.0, 0.0), height=1, top_size=(1, 1e3)), "top_size[1]", "<= 10"),
        (lambda: Chair(center=(1.0, 0.0), back_height=1e3), "back_height", "<= 5.0"),
    ],
)
def test_absurd_object_values_are_refused_naming_the_field_and_the_bound(build, field, bound):
    with pytest.raises(InputError) as caught:
        build()
    assert caught.value.field == field
    assert bound in caught.value.reason


def test_a_scene_file_with_an_absurd_value_names_its_path(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(
        json.dumps({"objects": [{"kind": "gap", "center": [1, 0], "width": 1e6, "depth": 0.3}]})
    )
    with pytest.raises(InputError, match=r"objects\[0\]\.width: must be <= 10\.0"):
        load_scene(path)


def test_a_scene_holds_at_most_max_objects():
    many = tuple(Sphere(center=(1.0 + 0.01 * i, 0.0), radius=0.01) for i in range(MAX_OBJECTS))
    assert len(Scene(objects=many).objects) == MAX_OBJECTS
    with pytest.raises(InputError, match="at most 100 elements") as caught:
        Scene.from_dict({"objects": [{"kind": "sphere", "center": [1, 0], "radius": 0.1}] * 101})
    assert caught.value.field == "objects"


@pytest.mark.parametrize(
    "sampler, params, field, bound",
    [
        ("clutter", {"max_objects": 1_000_000}, "params.max_objects", "<= 100"),
        ("hanging", {"min_objects": 101, "max_objects": 200}, "params.min_objects", "<= 100"),
        ("clutter", {"max_tries_per_object": 10**9}, "params.max_tries_per_object", "<= 1000"),
        ("furniture", {"max_tries": MAX_TRIES + 1}, "params.max_tries", "<= 1000"),
        ("gap", {"width_range_m": (0.1, 1e6)}, "params.width_range_m[1]", "<= 10.0"),
        ("gap", {"depth_range_m": (0.1, 6)}, "params.depth_range_m[1]", "<= 5.0"),
        ("gap", {"distance_range_m": (0.1, 1e3)}, "params.distance_range_m[1]", "<= 40.0"),
        ("clutter", {"x_range_m": (0.3, 1e308)}, "params.x_range_m[1]", "<= 40.0"),
        ("clutter", {"box_side_range_m": (0.1, 1e308)}, "params.box_side_range_m[1]", "<= 10"),
        ("hanging", {"z_range_m": (0.0, 100.0)}, "params.z_range_m[1]", "<= 5.0"),
        ("ramp", {"slope_range_deg": (1.0, 80.0)}, "params.slope_range_deg", "<= 5.0 m"),
        ("furniture", {"wooden_height_range_m": (0.2, 9)}, "params.wooden_height_range_m[1]", "5"),
        ("gap", {"robot_half_width_m": 3.0}, "params.robot_half_width_m", "<= 2.5"),
    ],
)
def test_absurd_sampler_parameters_are_refused_before_any_draw(sampler, params, field, bound):
    with pytest.raises(InputError) as caught:
        resolve_params(sampler, params)
    assert caught.value.field == field
    assert bound in caught.value.reason


def test_cli_max_objects_a_million_is_refused_with_one_line(tmp_path, capsys):
    out = tmp_path / "scene.json"
    code = main(
        ["scene", "--sampler", "clutter", "--out", str(out), "--param", "max_objects=1000000"]
    )
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "max_objects" in err and "100" in err
    assert not out.exists()


# -- deeply nested JSON ----------------------------------------------------------------------


@pytest.mark.parametrize("depth", [MAX_JSON_DEPTH + 1, 2_000, 100_000])
def test_deeply_nested_scene_json_is_refused_with_one_line(tmp_path, capsys, depth):
    path = tmp_path / "deep.json"
    path.write_text('{"objects": ' + "[" * depth + "]" * depth + "}")
    with pytest.raises(InputError, match="nests deeper than") as caught:
        load_scene(path)
    assert caught.value.field == "scene"
    assert caught.value.value == str(path)
    assert main(["simulate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nests deeper" in err
