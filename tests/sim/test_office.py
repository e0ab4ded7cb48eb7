"""The ``office`` sampler (paper 5.5): a walled room of office objects and a start pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from afford.cli import main
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.io.scenes import load_scene
from afford.sim import sample_scene
from afford.sim.footprint import bounding_radius, footprint_corners
from afford.sim.plot import WALL_COLOUR, top_view
from afford.sim.room import ROBOT_FOOTPRINT_M
from afford.sim.samplers import OfficeAheadParams, OfficeParams, resolve_params
from afford.sim.samplers.params import ROBOT_HEIGHT_M
from afford.sim.scanner import cast_rays
from afford.sim.scene import Box, Chair, Cylinder, HangingBox, Scene, Sphere, Table
from afford.sim.world import World

SEEDS = range(20)
P = OfficeParams()
ROBOT_LENGTH, ROBOT_WIDTH = ROBOT_FOOTPRINT_M


def office_kinds(scene: Scene) -> dict[str, list]:
    """The scene's objects sorted into the office's things by their builds."""
    out: dict[str, list] = {
        k: []
        for k in (
            "high_table",
            "coffee_table",
            "shelf_bay",
            "shelf_board",
            "bin",
            "pole",
            "foot",
            "chair",
            "box",
            "ball",
            "lying_cylinder",
        )
    }
    for obj in scene.objects:
        if isinstance(obj, Table):
            if obj.height >= P.shelf_height_range_m[0]:
                out["shelf_bay"].append(obj)
            elif obj.height >= P.high_table_height_range_m[0]:
                out["high_table"].append(obj)
            else:
                out["coffee_table"].append(obj)
        elif isinstance(obj, HangingBox):
            out["shelf_board"].append(obj)
        elif isinstance(obj, Cylinder) and obj.lying:
            out["lying_cylinder"].append(obj)
        elif isinstance(obj, Cylinder):
            out["pole" if obj.radius == P.coat_hanger_pole_radius_m else "bin"].append(obj)
        elif isinstance(obj, Box):
            out["foot" if obj.size[1] == 0.04 else "box"].append(obj)
        elif isinstance(obj, Chair):
            out["chair"].append(obj)
        elif isinstance(obj, Sphere):
            out["ball"].append(obj)
    return out


def things(scene: Scene) -> list[tuple[tuple[float, float], float]]:
    """(centre, bounding radius) of each thing the sampler placed: single objects by their own
    circle, the shelf (its bays) and the coat stand (pole and feet) as one each."""
    kinds = office_kinds(scene)
    out = []
    for kind in ("high_table", "coffee_table", "bin", "chair", "box", "ball", "lying_cylinder"):
        out.extend((obj.center, bounding_radius(obj)) for obj in kinds[kind])
    bays = kinds["shelf_bay"]
    centre = tuple(np.mean([b.center for b in bays], axis=0))
    bay, depth = bays[0].top_size
    out.append((centre, math.hypot(len(bays) * bay / 2, depth / 2)))
    out.extend((pole.center, P.coat_hanger_foot_span_m / 2) for pole in kinds["pole"])
    return out


@pytest.fixture(scope="module")
def rooms() -> list[Scene]:
    return [sample_scene("office", seed=s) for s in SEEDS]


def test_reproducible_for_a_seed_and_drawn_again_from_its_record(rooms):
    assert sample_scene("office", seed=3).to_json() == sample_scene("office", seed=3).to_json()
    assert len({scene.to_json() for scene in rooms}) == len(rooms)
    scene = rooms[5]
    assert sample_scene("office", seed=5, params=scene.params) == scene
    assert Scene.from_json(scene.to_json()) == scene
    assert scene.name == "office seed=5" and scene.sampler == "office"


def test_every_kind_is_present_with_the_default_counts(rooms):
    expected = {
        "high_table": P.n_high_tables,
        "coffee_table": P.n_coffee_tables,
        "shelf_bay": P.n_shelves * P.shelf_bays,
        "shelf_board": P.n_shelves * P.shelf_bays * P.shelf_boards,
        "bin": P.n_bins,
        "pole": P.n_coat_hangers,
        "foot": 2 * P.n_coat_hangers,
        "chair": P.n_chairs,
        "box": P.n_boxes,
        "ball": P.n_balls,
        "lying_cylinder": P.n_lying_cylinders,
    }
    for scene in rooms:
        counts = {kind: len(objects) for kind, objects in office_kinds(scene).items()}
        assert counts == expected
        assert 15 <= sum(expected[k] for k in expected if k not in ("shelf_board", "foot")) <= 25


def test_no_overlaps_nothing_near_the_start_everything_inside_the_walls(rooms):
    for scene in rooms:
        x0, x1, y0, y1 = scene.room.bounds()
        start = scene.start
        placed = things(scene)
        for i, (c, r) in enumerate(placed):
            assert math.dist(c, (start.x, start.y)) - r >= P.start_clearance_m - 1e-9
            for c2, r2 in placed[i + 1 :]:
                assert math.dist(c, c2) >= r + r2 + P.min_spacing_m - 1e-9
        m = P.wall_margin_m
        for obj in scene.objects:
            if isinstance(obj, Cylinder) and obj.lying:
                r = bounding_radius(obj)
                corners = [
                    (obj.center[0] + sx * r, obj.center[1] + sy * r)
                    for sx in (-1, 1)
                    for sy in (-1, 1)
                ]
            else:
                corners = footprint_corners(obj)
            for x, y in corners:
                assert x0 + m - 1e-9 <= x <= x1 - m + 1e-9 and y0 + m - 1e-9 <= y <= y1 - m + 1e-9
        # The robot's start clears the walls by its margin.
        reach = math.hypot(*ROBOT_FOOTPRINT_M) / 2 + P.start_wall_margin_m
        assert x0 + reach <= start.x <= x1 - reach and y0 + reach <= start.y <= y1 - reach


def test_high_tables_clear_the_robot_coffee_tables_do_not_shelves_are_too_narrow(rooms):
    for scene in rooms:
        kinds = office_kinds(scene)
        for table in kinds["high_table"]:
            assert table.height - table.top_thickness > ROBOT_HEIGHT_M
            for side in table.top_size:  # the apertures between the legs
                assert side - 2 * table.leg_thickness > ROBOT_LENGTH
        for table in kinds["coffee_table"]:
            assert table.height - table.top_thickness < ROBOT_HEIGHT_M
        for bay in kinds["shelf_bay"]:
            for side in bay.top_size:
                assert side - 2 * bay.leg_thickness < ROBOT_WIDTH
        # The bays stand side by side: the legs of neighbours meet, no aperture between them.
        first, second = kinds["shelf_bay"][:2]
        assert math.dist(first.center, second.center) == pytest.approx(first.top_size[0])
        for board in kinds["shelf_board"]:
            assert board.center[2] >= P.shelf_lowest_board_m


def test_counts_and_room_size_are_parameters():
    scene = sample_scene(
        "office",
        seed=1,
        params={"room_size_m": [7.0, 5.0], "n_balls": 6, "n_chairs": 0, "n_high_tables": 1},
    )
    kinds = office_kinds(scene)
    assert len(kinds["ball"]) == 6 and not kinds["chair"] and len(kinds["high_table"]) == 1
    assert scene.room.size_m == (7.0, 5.0)
    empty = sample_scene(
        "office",
        seed=1,
        params={f: 0 for f in OfficeParams.__dataclass_fields__ if f.startswith("n_")},
    )
    assert empty.objects == () and empty.room is not None and empty.start is not None


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"high_table_height_range_m": [0.4, 0.8]}, "params.high_table_height_range_m"),
        ({"high_table_width_range_m": [0.45, 1.0]}, "params.high_table_width_range_m"),
        ({"coffee_table_height_range_m": [0.3, 0.6]}, "params.coffee_table_height_range_m"),
        ({"shelf_bay_width_range_m": [0.36, 0.6]}, "params.shelf_bay_width_range_m"),
        ({"shelf_depth_range_m": [0.05, 0.3]}, "params.shelf_depth_range_m"),
        ({"shelf_height_range_m": [0.5, 1.6]}, "params.shelf_height_range_m"),
        ({"room_size_m": [1.0, 6.0]}, "params.room_size_m"),
        ({"room_size_m": [50.0, 6.0]}, "params.room_size_m[0]"),
        ({"n_balls": 101}, "params.n_balls"),
        ({"n_balls": 60, "n_boxes": 40}, "params.n_balls"),
        ({"shelf_bays": 0}, "params.shelf_bays"),
        ({"yaw_range_deg": [10, -10]}, "params.yaw_range_deg"),
        ({"coat_hanger_foot_span_m": 0.04}, "params.coat_hanger_foot_span_m"),
    ],
)
def test_bad_office_params_name_the_field(params, field):
    with pytest.raises(InputError) as caught:
        resolve_params("office", params)
    assert caught.value.field == field


def test_the_office_compiles_the_robot_stands_at_its_start_and_the_scan_sees_the_walls():
    scene = sample_scene("office", seed=3)
    world = World(scene)
    world.settle()
    pose = world.pose()
    assert math.hypot(pose.x - scene.start.x, pose.y - scene.start.y) < 0.005
    assert abs((pose.yaw_deg - scene.start.yaw_deg + 180) % 360 - 180) < 0.2
    spec = ScannerSpec(n_rows_raw=60, n_cols_raw=60)
    ranges = cast_rays(world, spec)
    # Closed by walls: every ray level with the scanner returns (nothing reads no-return).
    middle = ranges[spec.raw_shape[0] // 2 - 2 : spec.raw_shape[0] // 2 + 2]
    assert np.all(middle < spec.max_range_m)
    np.testing.assert_allclose(ranges, cast_rays(world, spec, method="plain"), atol=1e-9)


def test_the_office_top_view_renders(tmp_path):
    scene = sample_scene("office", seed=3)
    figure = top_view(scene)
    ax = figure.axes[0]
    walls = [p for p in ax.patches if to_rgb(p.get_facecolor()) == to_rgb(WALL_COLOUR)]
    assert len(walls) == 4
    figure.canvas.draw()
    pixels = np.asarray(figure.canvas.buffer_rgba())[..., :3]
    assert pixels.std() > 10
    out, png = tmp_path / "office.json", tmp_path / "office.png"
    assert (
        main(["scene", "--sampler", "office", "--seed", "3", "--out", str(out), "--png", str(png)])
        == 0
    )
    assert load_scene(out) == scene and png.stat().st_size > 10_000


def test_office_ahead_draws_its_share_of_objects_in_the_robots_way_and_leaves_office_alone():
    def ahead_of_start(scene: Scene, p: OfficeAheadParams) -> float:
        """The share of the scene's objects (parts of a shelf or a coat stand each) whose centre
        lies in the sector ahead of the start."""
        start, inside = scene.start, 0
        placed = [obj.center for obj in scene.objects]
        for centre in placed:
            x, y = centre[0], centre[1]
            distance = math.hypot(x - start.x, y - start.y)
            bearing = math.degrees(math.atan2(y - start.y, x - start.x)) - start.yaw_deg
            bearing = (bearing + 180.0) % 360.0 - 180.0
            low, high = p.ahead_distance_range_m
            inside += (
                low - 0.01 <= distance <= high + 0.01 and abs(bearing) <= p.ahead_half_angle_deg
            )
        return inside / len(placed)

    every = OfficeAheadParams(ahead_share=1.0)
    assert every.start_clearance_m == 0.35 and every.start_wall_margin_m == 0.05
    crowded = [sample_scene("office-ahead", seed=s, params={"ahead_share": 1.0}) for s in range(6)]
    half = [sample_scene("office-ahead", seed=s) for s in range(6)]
    uniform = [sample_scene("office", seed=s) for s in range(6)]
    share = {
        name: np.mean([ahead_of_start(s, every) for s in scenes])
        for name, scenes in (("crowded", crowded), ("half", half), ("uniform", uniform))
    }
    # The sector holds a few things only (the large ones are drawn first); the rest of the
    # objects find their place elsewhere in the room, so every room keeps office's counts.
    assert share["crowded"] > 3 * share["uniform"] and share["half"] > 2 * share["uniform"]
    assert {len(s.objects) for s in crowded + half} == {len(uniform[0].objects)}
    assert sample_scene("office-ahead", seed=2, params=half[2].params) == half[2]
    # office's rooms are those of every earlier run, draw for draw.
    assert "ahead_share" not in uniform[0].params
    with pytest.raises(InputError) as caught:
        resolve_params("office-ahead", {"ahead_share": 1.5})
    assert caught.value.field == "params.ahead_share"
