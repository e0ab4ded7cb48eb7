"""Scene specs: JSON round trips, validation, samplers, ``--param`` and ``afford scene``."""

from __future__ import annotations

import dataclasses
import json
import math
import random
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from afford.cli import main
from afford.commands.params import parse_sampler_params
from afford.errors import InputError
from afford.io.scenes import load_scene, save_scene
from afford.sim import SAMPLERS, sample_scene
from afford.sim.plot import save_top_view
from afford.sim.samplers import ClutterParams, resolve_params
from afford.sim.scene import (
    OBJECT_KINDS,
    Box,
    Chair,
    Cylinder,
    Gap,
    HangingBox,
    Part,
    Ramp,
    Scene,
    Sphere,
    Table,
    bounding_radius,
    footprint_corners,
)

ROBOT_HALF_LENGTH, ROBOT_HALF_WIDTH = 0.215, 0.19

ONE_OF_EACH = (
    Box(center=(1.0, 0.1 + 0.2), size=(0.3, 0.2, 0.1 / 3), yaw_deg=12.5, mass_kg=50.0),
    Sphere(center=(0.6, -0.25), radius=0.123456789012345),
    Cylinder(center=(1.2, 0.5), radius=0.08, length=0.4),
    Cylinder(
        center=(0.9, -0.7), radius=0.05, length=0.6, lying=True, axis_yaw_deg=-33.0, mass_kg=3.0
    ),
    Ramp(center=(2.0, 0.0), width=0.8, length=1.1, slope_deg=17.0, yaw_deg=-20.0),
    Gap(center=(3.0, 0.0), width=0.2, depth=0.3, yaw_deg=10.0),
    Gap(center=(4.0, 0.2), width=0.25, depth=0.4, yaw_deg=190.0),
    HangingBox(center=(0.8, 0.0, 0.7), size=(0.1, 0.15, 0.2), yaw_deg=45.0),
    Table(center=(1.5, -0.4), height=0.62, top_size=(0.9, 0.6), yaw_deg=30.0),
    Table(
        center=(1.5, 0.9),
        height=0.72,
        top_size=(1.0, 0.6),
        leg_thickness=0.025,
        variant="iron",
        bar_height=0.3,
    ),
    Chair(center=(0.9, 1.0), yaw_deg=-90.0),
)


def full_scene() -> Scene:
    return Scene(objects=ONE_OF_EACH, name="every kind", sampler=None, params={"note": [1, 2.5]})


def scene_json(*objects: dict) -> str:
    return json.dumps({"objects": list(objects)})


GOOD_BOX = {"kind": "box", "center": [1.0, 0.0], "size": [0.3, 0.3, 0.3], "yaw_deg": 0.0}


# -- round trips ------------------------------------------------------------------------------


@pytest.mark.parametrize("obj", ONE_OF_EACH, ids=lambda o: o.kind)
def test_every_kind_round_trips_exactly(obj):
    scene = Scene(objects=(obj,))
    again = Scene.from_json(scene.to_json())
    assert again == scene
    assert again.objects[0] == obj
    assert type(again.objects[0]) is type(obj)


def test_scene_round_trips_through_a_file(tmp_path):
    scene = full_scene()
    path = save_scene(scene, tmp_path / "scene.json")
    assert load_scene(path) == scene
    written = json.loads(path.read_text())
    assert written["versions"]["afford"]
    assert written["objects"][0] == {
        "kind": "box",
        "center": [1.0, 0.30000000000000004],
        "size": [0.3, 0.2, 0.1 / 3],
        "yaw_deg": 12.5,
        "mass_kg": 50.0,
    }


def test_save_scene_refuses_to_overwrite_unless_asked(tmp_path):
    path = save_scene(Scene(), tmp_path / "s.json")
    with pytest.raises(InputError) as info:
        save_scene(full_scene(), path)
    assert "exists" in str(info.value)
    assert load_scene(path) == Scene()
    save_scene(full_scene(), path, overwrite=True)
    assert load_scene(path) == full_scene()


def test_lists_become_tuples_and_ints_floats():
    box = Box(center=[1, 0], size=[1, 2, 3])
    assert box.center == (1.0, 0.0) and isinstance(box.center, tuple)
    assert isinstance(box.size[0], float)
    assert Scene(objects=[box]).objects == (box,)


def test_parts_of_tables_and_chairs_in_world_frame():
    table = Table(center=(1.0, 0.0), height=0.7, top_size=(1.0, 0.6), yaw_deg=90.0)
    parts = {p.name: p for p in table.parts()}
    assert set(parts) == {"top", "leg0", "leg1", "leg2", "leg3"}
    assert all(isinstance(p, Part) for p in parts.values())
    top = parts["top"]
    assert top.center == pytest.approx((1.0, 0.0, 0.7 - 0.015))
    assert top.size == pytest.approx((1.0, 0.6, 0.03))
    # Yaw 90: the top's local +x (its 1 m side) points along world +y.
    leg = parts["leg0"]
    assert leg.center == pytest.approx((1.0 - 0.275, 0.475, (0.7 - 0.03) / 2))
    assert leg.center[2] + leg.size[2] / 2 == pytest.approx(0.7 - 0.03)

    iron = Table(
        center=(0.0, 0.0),
        height=0.7,
        top_size=(1.0, 0.6),
        leg_thickness=0.02,
        variant="iron",
        bar_height=0.2,
    )
    bars = [p for p in iron.parts() if p.name.startswith("bar")]
    assert len(bars) == 4 and all(p.center[2] == 0.2 for p in bars)
    default_bars = Table(center=(0, 0), height=0.7, top_size=(1, 0.6), variant="iron")
    assert default_bars.resolved_bar_height == pytest.approx((0.7 - 0.03) / 2)

    chair = {p.name: p for p in Chair(center=(2.0, 0.0)).parts()}
    assert set(chair) == {"seat", "leg0", "leg1", "leg2", "leg3", "back"}
    assert chair["back"].center[0] > 2.0  # back at the far edge at yaw 0
    assert chair["back"].center[2] == pytest.approx(0.45 + 0.45 / 2)
    assert HangingBox(center=(1, 0, 1), size=(1, 1, 1)).parts()[0].center == (1.0, 0.0, 1.0)


# -- validation -------------------------------------------------------------------------------

BAD_SCENES = [
    ("not json at all", "scene"),
    ("[1, 2]", "scene"),
    ('{"objects": 3}', "objects"),
    ("{}", "objects"),
    ('{"objects": [], "colour": "red"}', "colour"),
    (scene_json(GOOD_BOX, 7), "objects[1]"),
    (scene_json({"kind": "boat", "center": [0, 0]}), "objects[0]"),
    (scene_json({"center": [0, 0]}), "objects[0]"),
    (scene_json({"kind": "box", "center": [1, 0]}), "objects[0].size"),
    (scene_json({**GOOD_BOX, "colour": "red"}), "objects[0].colour"),
    (scene_json({**GOOD_BOX, "size": "big"}), "objects[0].size"),
    (scene_json({**GOOD_BOX, "size": [0.3, "a", 0.3]}), "objects[0].size[1]"),
    (scene_json(GOOD_BOX, {**GOOD_BOX, "size": [0.3, -0.1, 0.3]}), "objects[1].size[1]"),
    (scene_json({**GOOD_BOX, "size": [0.3, 0.0, 0.3]}), "objects[0].size[1]"),
    ('{"objects": [{"kind": "box", "center": [1, 0], "size": [NaN, 1, 1]}]}', "objects[0].size[0]"),
    (
        '{"objects": [{"kind": "sphere", "center": [1, 0], "radius": Infinity}]}',
        "objects[0].radius",
    ),
    (scene_json({**GOOD_BOX, "center": [1, 0, 0]}), "objects[0].center"),
    (scene_json({**GOOD_BOX, "yaw_deg": "north"}), "objects[0].yaw_deg"),
    (scene_json({**GOOD_BOX, "mass_kg": -1}), "objects[0].mass_kg"),
    (scene_json({"kind": "sphere", "center": [1, 0], "radius": True}), "objects[0].radius"),
    (scene_json({"kind": "sphere", "center": [1, 0], "radius": 0}), "objects[0].radius"),
    (
        scene_json(
            {"kind": "cylinder", "center": [1, 0], "radius": 0.1, "length": 0.2, "lying": "yes"}
        ),
        "objects[0].lying",
    ),
    (
        scene_json({"kind": "ramp", "center": [1, 0], "width": 1, "length": 1, "slope_deg": 90}),
        "objects[0].slope_deg",
    ),
    (
        scene_json({"kind": "ramp", "center": [1, 0], "width": 1, "length": 1, "slope_deg": 0}),
        "objects[0].slope_deg",
    ),
    (scene_json({"kind": "gap", "center": [1, 0], "width": 0.2, "depth": -1}), "objects[0].depth"),
    (
        scene_json({"kind": "hanging_box", "center": [1, 0], "size": [1, 1, 1]}),
        "objects[0].center[2]",
    ),
    (
        scene_json(
            {
                "kind": "table",
                "center": [1, 0],
                "height": 0.7,
                "top_size": [1, 1],
                "variant": "steel",
            }
        ),
        "objects[0].variant",
    ),
    (
        scene_json(
            {"kind": "table", "center": [1, 0], "height": 0.7, "top_size": [1, 1], "variant": 3}
        ),
        "objects[0].variant",
    ),
    (
        scene_json(
            {
                "kind": "table",
                "center": [1, 0],
                "height": 0.7,
                "top_size": [1, 1],
                "bar_height": 0.2,
            }
        ),
        "objects[0].bar_height",
    ),
    (
        scene_json(
            {
                "kind": "table",
                "center": [1, 0],
                "height": 0.7,
                "top_size": [1, 1],
                "variant": "iron",
                "bar_height": 0.9,
            }
        ),
        "objects[0].bar_height",
    ),
    (
        scene_json(
            {
                "kind": "table",
                "center": [1, 0],
                "height": 0.7,
                "top_size": [0.2, 1],
                "leg_thickness": 0.15,
            }
        ),
        "objects[0].leg_thickness",
    ),
    (
        scene_json({"kind": "chair", "center": [1, 0], "seat_size": [0.4]}),
        "objects[0].seat_size[1]",
    ),
    (
        scene_json(
            {"kind": "gap", "center": [1, 0], "width": 0.3, "depth": 0.3},
            GOOD_BOX,
            {"kind": "gap", "center": [1.2, 0.5], "width": 0.3, "depth": 0.3},
        ),
        "objects[2].center",
    ),
    (
        scene_json(
            {"kind": "gap", "center": [1, 0], "width": 0.3, "depth": 0.3},
            {"kind": "gap", "center": [3, 0], "width": 0.3, "depth": 0.3, "yaw_deg": 5},
        ),
        "objects[1].yaw_deg",
    ),
    ('{"objects": [], "name": 5}', "name"),
    ('{"objects": [], "params": [1]}', "params"),
    ('{"objects": [], "format": "other"}', "format"),
]


@pytest.mark.parametrize(("text", "field"), BAD_SCENES)
def test_bad_scenes_name_the_field(text, field):
    with pytest.raises(InputError) as info:
        Scene.from_json(text)
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_parallel_gaps_that_do_not_overlap_are_fine():
    near = Gap(center=(1.0, 0.0), width=0.3, depth=0.3, yaw_deg=30.0)
    # Same line family (yaw + 180) and touching but not overlapping.
    offset = 1.0 * math.cos(math.radians(30.0)) + 0.3
    far = Gap(
        center=(offset * math.cos(math.radians(30.0)), offset * math.sin(math.radians(30.0))),
        width=0.3,
        depth=0.5,
        yaw_deg=210.0,
    )
    assert len(Scene(objects=(near, far)).gaps()) == 2
    with pytest.raises(InputError, match="overlaps"):
        Scene(objects=(near, Gap(center=far.center, width=0.31, depth=0.5, yaw_deg=30.0)))


def test_direct_construction_validates_too():
    with pytest.raises(InputError) as info:
        Box(center=(0, 0), size=(1, 1, -1))
    assert str(info.value) == "size[2]: must be > 0.0 (got -1)"
    with pytest.raises(InputError) as info:
        Table(center=(0, 0), height=0.7, top_size=(1, 1), bar_height=0.2)
    assert str(info.value) == "bar_height: only iron tables have bars (got 0.2)"
    with pytest.raises(InputError) as info:
        Scene(objects=("box",))
    assert info.value.field == "objects[0]"


def test_load_scene_reports_missing_and_bad_files(tmp_path):
    with pytest.raises(InputError) as info:
        load_scene(tmp_path / "absent.json")
    assert info.value.field == "scene"
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="not JSON"):
        load_scene(bad)


# -- samplers ---------------------------------------------------------------------------------

SEEDS = range(150)


def corners_min_x(obj) -> float:
    return min(x for x, _ in footprint_corners(obj))


@pytest.fixture(scope="module")
def sampled():
    return {name: [sample_scene(name, seed=s) for s in SEEDS] for name in SAMPLERS}


def test_every_sampler_round_trips_and_records_itself(sampled):
    for name, scenes in sampled.items():
        defaults = resolve_params(name)
        for seed, scene in zip(SEEDS, scenes, strict=True):
            assert scene.sampler == name
            assert Scene.from_json(scene.to_json()) == scene
            # The recorded params draw the same scene again.
            assert sample_scene(name, seed=seed, params=scene.params) == scene
            assert resolve_params(name, scene.params) == defaults


def test_clutter_respects_its_ranges(sampled):
    p = ClutterParams()
    counts, kinds = set(), set()
    for scene in sampled["clutter"]:
        counts.add(len(scene.objects))
        assert 0 <= len(scene.objects) <= 12
        for i, obj in enumerate(scene.objects):
            assert p.x_range_m[0] <= obj.center[0] <= p.x_range_m[1]
            assert p.y_range_m[0] <= obj.center[1] <= p.y_range_m[1]
            assert corners_min_x(obj) >= 0.30 - 1e-12
            if isinstance(obj, Box):
                kinds.add("box")
                assert all(0.10 <= s <= 0.40 for s in obj.size[:2])
                assert 0.10 <= obj.size[2] <= 0.60
            elif isinstance(obj, Sphere):
                kinds.add("sphere")
                assert 0.05 <= obj.radius <= 0.20
            elif isinstance(obj, Cylinder) and obj.lying:
                kinds.add("lying_cylinder")
                assert 0.03 <= obj.radius <= 0.15 and 0.20 <= obj.length <= 0.80
            else:
                assert isinstance(obj, Cylinder)
                kinds.add("cylinder")
                assert 0.05 <= obj.radius <= 0.20 and 0.10 <= obj.length <= 0.60
            for other in scene.objects[:i]:
                distance = math.dist(obj.center, other.center)
                assert distance >= bounding_radius(obj) + bounding_radius(other) - 1e-12
    assert kinds == {"box", "sphere", "cylinder", "lying_cylinder"}
    assert 0 in counts and max(counts) >= 11  # the count is spread over 0..12


@pytest.mark.parametrize("types", [("sphere",), ("lying_cylinder",), ("box", "cylinder")])
def test_clutter_types_restrict_the_kinds(types):
    seen = set()
    for seed in range(60):
        for obj in sample_scene("clutter", seed=seed, params={"types": types}).objects:
            if isinstance(obj, Cylinder):
                seen.add("lying_cylinder" if obj.lying else "cylinder")
            else:
                seen.add(obj.kind)
    assert seen == set(types)


def test_hanging_boxes_stay_in_their_volume_and_off_the_robot(sampled):
    counts = set()
    for scene in sampled["hanging"]:
        counts.add(len(scene.objects))
        for box in scene.objects:
            assert isinstance(box, HangingBox)
            assert all(0.05 <= s <= 0.20 for s in box.size)
            x, y, z = box.center
            assert 0.3 <= x <= 1.3 and -0.5 <= y <= 0.5 and 0.0 <= z <= 1.0
            assert z - box.size[2] / 2 >= 0.0  # above the floor
            xs = [c[0] for c in footprint_corners(box)]
            ys = [c[1] for c in footprint_corners(box)]
            clear = (
                min(xs) > ROBOT_HALF_LENGTH
                or min(ys) > ROBOT_HALF_WIDTH
                or max(ys) < -ROBOT_HALF_WIDTH
                or z - box.size[2] / 2 > 0.48
            )
            assert clear
    assert 0 in counts and max(counts) >= 11


def test_ramp_sampler_ranges(sampled):
    for scene in sampled["ramp"]:
        (ramp,) = scene.objects
        assert isinstance(ramp, Ramp)
        assert 0.3 - 1e-12 <= corners_min_x(ramp) <= 1.0 + 1e-12
        assert -45 <= ramp.yaw_deg <= 45 and 0 < ramp.slope_deg <= 40
        assert 0.4 <= ramp.width <= 1.5 and 0.4 <= ramp.length <= 1.5
        assert ramp.height == pytest.approx(ramp.length * math.tan(math.radians(ramp.slope_deg)))


def test_gap_sampler_ranges_and_keeps_the_trench_ahead_of_the_body(sampled):
    body = np.array(
        [[sx * ROBOT_HALF_LENGTH, sy * ROBOT_HALF_WIDTH] for sx in (1, -1) for sy in (1, -1)]
    )
    for scene in sampled["gap"]:
        (gap,) = scene.objects
        assert isinstance(gap, Gap)
        assert 0 < gap.width <= 0.45 and 0.2 <= gap.depth <= 0.5 and -45 <= gap.yaw_deg <= 45
        normal = np.array(
            [math.cos(math.radians(gap.yaw_deg)), math.sin(math.radians(gap.yaw_deg))]
        )
        near, _far = gap.offset_interval()
        distance = near - (body @ normal).max()
        assert 0.10 - 1e-12 <= distance <= 1.00 + 1e-12


def test_furniture_sampler_covers_all_three_and_varies_wooden_height(sampled):
    kinds, heights = set(), []
    for scene in sampled["furniture"]:
        (obj,) = scene.objects
        assert corners_min_x(obj) >= 0.30 - 1e-12
        if isinstance(obj, Chair):
            kinds.add("chair")
            assert obj.seat_height == 0.45
        elif obj.variant == "iron":
            kinds.add("iron_table")
            assert 0.05 <= obj.bar_height <= 0.65
        else:
            kinds.add("wooden_table")
            assert 0.2 <= obj.height <= 0.8
            heights.append(obj.height)
    assert kinds == {"chair", "iron_table", "wooden_table"}
    # Sometimes the 0.48 m robot fits under the top, sometimes not.
    assert min(heights) - 0.03 < 0.48 < max(heights) - 0.03


def test_same_seed_same_scene_and_seeds_differ():
    for name in SAMPLERS:
        assert sample_scene(name, seed=11).to_json() == sample_scene(name, seed=11).to_json()
        differ = {sample_scene(name, seed=s).to_json() for s in range(5)}
        assert len(differ) > 1
    seq = np.random.SeedSequence(5)
    assert sample_scene("clutter", seed=seq) == sample_scene(
        "clutter", seed=np.random.SeedSequence(5)
    )
    assert sample_scene("gap", seed=np.random.default_rng(3)) == sample_scene(
        "gap", seed=np.random.default_rng(3)
    )


def test_samplers_leave_global_random_state_alone():
    # The legacy global state is exactly what must stay untouched.
    np.random.seed(123)  # noqa: NPY002
    expected = np.random.random()  # noqa: NPY002
    np.random.seed(123)  # noqa: NPY002
    py_state = random.getstate()
    sample_scene("clutter", seed=1)
    assert np.random.random() == expected  # noqa: NPY002
    assert random.getstate() == py_state


def test_params_override_and_are_recorded():
    scene = sample_scene(
        "clutter", seed=2, params={"min_objects": 3, "max_objects": 3, "x_range_m": [0.8, 1.0]}
    )
    assert len(scene.objects) <= 3
    assert scene.params["max_objects"] == 3 and scene.params["x_range_m"] == [0.8, 1.0]
    assert all(0.8 <= o.center[0] <= 1.0 for o in scene.objects)


@pytest.mark.parametrize(
    ("name", "params", "field"),
    [
        ("nope", None, "sampler"),
        ("clutter", {"bogus": 1}, "params.bogus"),
        ("clutter", {"types": ["boat"]}, "params.types[0]"),
        ("clutter", {"types": ["box", "box"]}, "params.types"),
        ("clutter", {"types": []}, "params.types"),
        ("clutter", {"max_objects": 2.5}, "params.max_objects"),
        ("clutter", {"min_objects": 5, "max_objects": 2}, "params.min_objects"),
        ("clutter", {"x_range_m": [2.0, 1.0]}, "params.x_range_m"),
        ("hanging", {"side_range_m": [-0.1, 0.2]}, "params.side_range_m[0]"),
        ("ramp", {"slope_range_deg": [0, 95]}, "params.slope_range_deg[1]"),
        ("gap", {"width_range_m": [0.1]}, "params.width_range_m[1]"),
        ("gap", {"yaw_range_deg": [-90, 0]}, "params.yaw_range_deg[0]"),
        ("furniture", {"iron_bar_height_range_m": [0.05, 2.0]}, "params.iron_bar_height_range_m"),
        ("furniture", {"wooden_height_range_m": [0.01, 0.5]}, "params.wooden_height_range_m"),
    ],
)
def test_bad_sampler_params_name_the_field(name, params, field):
    with pytest.raises(InputError) as info:
        sample_scene(name, seed=0, params=params)
    assert info.value.field == field


@pytest.mark.parametrize("seed", [-1, 1.5, True, "7"])
def test_bad_seeds(seed):
    with pytest.raises(InputError) as info:
        sample_scene("clutter", seed=seed)
    assert info.value.field == "seed"


def test_parse_params_converts_by_field_type():
    parsed = parse_sampler_params(
        ["max_objects=6", "types=box, sphere", "x_range_m=0.4,1.2", "keep_clear_x_m=0.5"], "clutter"
    )
    assert parsed == {
        "max_objects": 6,
        "types": ("box", "sphere"),
        "x_range_m": (0.4, 1.2),
        "keep_clear_x_m": 0.5,
    }
    assert parse_sampler_params(["above_floor=false"], "hanging") == {"above_floor": False}
    # 0.2.0's spellings of true and false keep working.
    assert parse_sampler_params(["above_floor=no"], "hanging") == {"above_floor": False}
    assert parse_sampler_params(["above_floor=on"], "hanging") == {"above_floor": True}
    assert parse_sampler_params(["side_range_m=0.1,0.3"], "hanging") == {"side_range_m": (0.1, 0.3)}
    for items, field in [
        (["max_objects"], "--param"),
        (["colour=red"], "--param"),
        (["max_objects=six"], "--param max_objects"),
        (["x_range_m=1"], "--param x_range_m[1]"),
        (["types=box,boat"], "--param types[1]"),
        (["keep_clear_x_m=nan"], "--param keep_clear_x_m"),
    ]:
        with pytest.raises(InputError) as info:
            parse_sampler_params(items, "clutter")
        assert info.value.field == field


# -- the command line -------------------------------------------------------------------------


def test_cli_scene_writes_json_and_png(tmp_path, capsys):
    out, png = tmp_path / "scene.json", tmp_path / "top.png"
    argv = [
        "scene",
        "--sampler",
        "clutter",
        "--seed",
        "7",
        "--out",
        str(out),
        "--png",
        str(png),
        "--param",
        "max_objects=6",
        "--param",
        "types=box,sphere",
    ]
    assert main(argv) == 0
    assert load_scene(out) == sample_scene(
        "clutter", seed=7, params={"max_objects": 6, "types": ["box", "sphere"]}
    )
    # The picture is the top view of the scene written (pixel for pixel), not just any PNG.
    again = save_top_view(load_scene(out), tmp_path / "again.png")
    assert imread(png).std() > 0.05 and np.array_equal(imread(png), imread(again))
    capsys.readouterr()
    assert main(argv) == 2  # exists
    assert main([*argv, "--overwrite", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert Scene.from_dict(printed) == load_scene(out)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--sampler", "nope"], "error: --sampler: unknown sampler; expected one of clutter, "),
        (["--sampler", "clutter", "--param", "bogus=1"], "error: --param: unknown parameter"),
        (
            ["--sampler", "clutter", "--param", "max_objects=x"],
            "error: --param max_objects: must be an integer (got 'x')",
        ),
        (
            ["--sampler", "clutter", "--param", "types=box,boat"],
            "error: --param types[1]: must be one of box, sphere, cylinder or lying_cylinder",
        ),
        (
            ["--sampler", "clutter", "--param", "x_range_m=2,1"],
            "error: --param x_range_m: low must not exceed high (got (2.0, 1.0))",
        ),
        (["--sampler", "clutter", "--seed", "-4"], "error: --seed: must be >= 0 (got -4)"),
        (["--sampler", "clutter", "--seed", "seven"], "error: "),
    ],
)
def test_cli_scene_bad_input_exits_2_with_one_line(tmp_path, capsys, extra, message):
    out = tmp_path / "s.json"
    assert main(["scene", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(message)
    assert not out.exists()


def test_cli_scene_checks_both_outputs_before_writing_either(tmp_path, capsys):
    out, png = tmp_path / "s.json", tmp_path / "top.png"
    png.write_bytes(b"mine")
    argv = ["scene", "--sampler", "ramp", "--out", str(out), "--png", str(png)]
    assert main(argv) == 2
    assert "--png" in capsys.readouterr().err
    assert not out.exists() and png.read_bytes() == b"mine"


# -- the documentation ------------------------------------------------------------------------

DOCS = Path(__file__).resolve().parents[2] / "docs" / "scenes.md"


def test_docs_example_is_a_valid_scene_and_every_parameter_is_documented():
    text = DOCS.read_text()
    example = text.split("```json\n", 1)[1].split("```", 1)[0]
    scene = Scene.from_json(example)
    assert {o.kind for o in scene.objects} == set(OBJECT_KINDS)
    sections = {name: text.split(f"### `{name}`", 1)[1].split("\n### ", 1)[0] for name in SAMPLERS}
    bases = {sampler.params: name for name, sampler in SAMPLERS.items()}
    for name, sampler in SAMPLERS.items():
        # A sampler whose parameters extend another's (office-ahead: office's) documents what
        # it adds or changes; the rest is in the base's table, which its section names.
        base = next((bases[b] for b in sampler.params.__mro__[1:] if b in bases), None)
        inherited = {}
        if base is not None:
            assert f"every `{base}` parameter" in sections[name], name
            inherited = {f.name: f.default for f in dataclasses.fields(SAMPLERS[base].params)}
        for f in dataclasses.fields(sampler.params):
            default = f.default
            shown = ", ".join(map(str, default)) if isinstance(default, tuple) else str(default)
            shown = shown.lower() if isinstance(default, bool) else shown
            where = base if f.name in inherited and inherited[f.name] == default else name
            assert f"| `{f.name}` | {shown} |" in sections[where], (name, f.name)
