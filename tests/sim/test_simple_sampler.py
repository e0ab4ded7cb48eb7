"""The ``simple`` sampler: only simple objects (never furniture), every fixed box one of the four
shapes within its ranges, nothing starting inside the robot or inside anything else."""

from __future__ import annotations

import collections
import math

import numpy as np
import pytest

from afford.errors import InputError
from afford.sim import sample_scene
from afford.sim.footprint import footprint_corners
from afford.sim.samplers import FIXED_TYPES, SimpleParams

SEEDS = range(300)
P = SimpleParams()


@pytest.fixture(scope="module")
def scenes():
    return [sample_scene("simple", seed=s) for s in SEEDS]


def shape_of(box) -> set[str]:
    """The shapes whose ranges ``box`` fits (a box may fit more than one)."""
    sx, sy, sz = box.size
    z_lo = box.center[2] - sz / 2

    def within(value, bounds):
        return bounds[0] - 1e-12 <= value <= bounds[1] + 1e-12

    shapes = set()
    if (
        within(sx, P.post_side_range_m)
        and within(sy, P.post_side_range_m)
        and within(sz, P.post_height_range_m)
        and math.isclose(z_lo, 0.0, abs_tol=1e-12)
    ):
        shapes.add("post")
    if (
        within(sx, P.bar_length_range_m)
        and sy == sz
        and within(sy, P.bar_section_range_m)
        and box.center[2] >= sz / 2 - 1e-12
        and (within(box.center[2], P.bar_z_range_m) or math.isclose(box.center[2], sz / 2))
    ):
        shapes.add("bar")
    if (
        within(sx, P.slab_side_range_m)
        and within(sy, P.slab_side_range_m)
        and within(sz, P.slab_thickness_range_m)
        and within(z_lo, P.slab_bottom_range_m)
    ):
        shapes.add("slab")
    if all(within(v, P.block_side_range_m) for v in box.size) and z_lo >= -1e-12:
        shapes.add("block")
    return shapes


def bounds(obj) -> tuple[np.ndarray, np.ndarray]:
    corners = np.array(footprint_corners(obj))
    if obj.kind == "hanging_box":
        z = (obj.center[2] - obj.size[2] / 2, obj.center[2] + obj.size[2] / 2)
    elif obj.kind == "box":
        z = (0.0, obj.size[2])
    elif obj.kind == "cylinder" and not obj.lying:
        z = (0.0, obj.length)
    else:
        z = (0.0, 2 * obj.radius)
    return (
        np.array([*corners.min(axis=0), z[0]]),
        np.array([*corners.max(axis=0), z[1]]),
    )


def apart(a, b, gap) -> bool:
    return bool(np.any(a[1] + gap <= b[0]) or np.any(b[1] + gap <= a[0]))


def test_only_simple_objects_and_every_shape_and_kind_appears(scenes):
    kinds = collections.Counter(o.kind for s in scenes for o in s.objects)
    assert set(kinds) == {"box", "sphere", "cylinder", "hanging_box"}
    assert not {"table", "chair"} & set(kinds)
    lying = sum(o.kind == "cylinder" and o.lying for s in scenes for o in s.objects)
    assert 0 < lying < kinds["cylinder"]
    shapes = collections.Counter()
    for scene in scenes:
        for box in (o for o in scene.objects if o.kind == "hanging_box"):
            fits = shape_of(box)
            assert fits, box  # every fixed box is one of the four shapes, within its ranges
            shapes.update(fits)
    assert set(shapes) == set(FIXED_TYPES)
    # The counts: uniform in [0, 6] fixed (a few dropped) and [0, 8] free.
    fixed = [sum(o.kind == "hanging_box" for o in s.objects) for s in scenes]
    free = [sum(o.kind != "hanging_box" for o in s.objects) for s in scenes]
    assert max(fixed) == 6 and min(fixed) == 0 and 2.6 < np.mean(fixed) < 3.4
    assert max(free) <= 8 and min(free) == 0 and np.mean(free) > 2.5
    # Some slabs leave room under them for the 0.48 m body, some do not.
    undersides = [
        o.center[2] - o.size[2] / 2
        for s in scenes
        for o in s.objects
        if o.kind == "hanging_box" and "slab" in shape_of(o) and "block" not in shape_of(o)
    ]
    assert min(undersides) < 0.3 and max(undersides) > 0.6


def test_nothing_starts_inside_the_robot_or_inside_another_object(scenes):
    robot = (
        np.array([-P.robot_half_length_m, -P.robot_half_width_m, 0.0]),
        np.array([P.robot_half_length_m, P.robot_half_width_m, P.robot_height_m]),
    )
    for scene in scenes:
        fixed = [o for o in scene.objects if o.kind == "hanging_box"]
        free = [o for o in scene.objects if o.kind != "hanging_box"]
        for box in fixed:
            assert apart(bounds(box), robot, P.robot_clearance_m - 1e-12)
        for obj in free:
            assert min(x for x, _ in footprint_corners(obj)) >= P.keep_clear_x_m - 1e-12
            for box in fixed:
                assert apart(bounds(obj), bounds(box), P.fixed_clearance_m - 1e-12)


def test_free_or_fixed_only_and_their_types():
    fixed_only = sample_scene("simple", seed=4, params={"max_free": 0, "min_fixed": 3})
    assert fixed_only.objects and all(o.kind == "hanging_box" for o in fixed_only.objects)
    posts = sample_scene(
        "simple", seed=5, params={"fixed_types": ["post"], "min_fixed": 6, "max_free": 0}
    )
    assert len(posts.objects) == 6 and all(shape_of(o) == {"post"} for o in posts.objects)
    free_only = sample_scene("simple", seed=6, params={"max_fixed": 0, "min_free": 4})
    assert len(free_only.objects) >= 4
    assert all(o.kind != "hanging_box" for o in free_only.objects)
    none = sample_scene("simple", seed=6, params={"max_fixed": 0, "max_free": 0})
    assert none.objects == ()


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"min_free": 5, "max_free": 2}, "min_free"),
        ({"min_fixed": 7}, "min_fixed"),
        ({"fixed_types": []}, "fixed_types"),
        ({"free_types": [], "max_free": 3}, "free_types"),
        ({"fixed_types": ["post", "post"]}, "fixed_types"),
        ({"fixed_types": ["table"]}, "fixed_types"),
        ({"slab_bottom_range_m": [0.9, 0.1]}, "slab_bottom_range_m"),
    ],
)
def test_bad_parameters_name_the_field(params, field):
    with pytest.raises(InputError) as caught:
        sample_scene("simple", seed=0, params=params)
    assert field in str(caught.value)


def test_empty_types_are_allowed_where_nothing_of_them_is_drawn():
    scene = sample_scene("simple", seed=1, params={"free_types": [], "max_free": 0})
    assert all(o.kind == "hanging_box" for o in scene.objects)
