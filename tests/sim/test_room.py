"""Rooms and start poses (afford.sim.room): the JSON, the checks, and what physics, the
scanner and the top view make of them."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from afford.errors import InputError
from afford.geometry import ScannerSpec, unit_directions
from afford.io.scenes import load_scene, save_scene
from afford.sim import Room, Start
from afford.sim.build import world_spec
from afford.sim.execution import run_behaviour
from afford.sim.plot import WALL_COLOUR, draw_path, draw_top_view
from afford.sim.robot import RobotSpec
from afford.sim.room import ROBOT_FOOTPRINT_M, WALL_NAMES, robot_corners
from afford.sim.scanner import StaticScene, cast_rays
from afford.sim.scene import Box, Scene, Sphere
from afford.sim.settings import SimConfig
from afford.sim.world import World

COARSE = ScannerSpec(n_rows_raw=120, n_cols_raw=120)
#: A 3 x 2 m room, the robot facing its +x wall (inner face at x = 1.5) from 0.5 m away.
SMALL = Room(size_m=(3.0, 2.0))
FACING_WALL = Start(x=1.5 - ROBOT_FOOTPRINT_M[0] / 2 - 0.5, y=0.0, yaw_deg=0.0)


def room_scene(**kw) -> Scene:
    return Scene(
        room=Room(size_m=(6.0, 4.0), center=(0.5, -0.25)),
        start=Start(x=-1.0, y=0.5, yaw_deg=120.0),
        objects=(Box(center=(1.5, 1.0), size=(0.3, 0.3, 0.4)), Sphere(center=(2, -1), radius=0.1)),
        **kw,
    )


# -- the data ---------------------------------------------------------------------------------


def test_room_and_start_round_trip_through_json_and_files(tmp_path):
    scene = room_scene(name="lab")
    data = scene.to_dict()
    assert data["room"] == {
        "size_m": [6.0, 4.0],
        "center": [0.5, -0.25],
        "wall_height_m": 2.0,
        "wall_thickness_m": 0.1,
    }
    assert data["start"] == {"x": -1.0, "y": 0.5, "yaw_deg": 120.0}
    assert Scene.from_json(scene.to_json()) == scene
    save_scene(scene, tmp_path / "room.json")
    assert load_scene(tmp_path / "room.json") == scene
    # Defaults may be left out.
    short = Scene.from_dict({"objects": [], "room": {}, "start": {"x": 1}})
    assert short.room == Room() and short.start == Start(x=1.0)


def test_a_scene_without_room_or_start_writes_exactly_the_old_keys():
    scene = Scene(objects=(Box(center=(1.0, 0.0), size=(0.3, 0.3, 0.3)),))
    assert list(scene.to_dict()) == [
        "format",
        "format_version",
        "name",
        "sampler",
        "params",
        "objects",
    ]
    # A start without a room is a valid scene too (the robot-centred frame, moved).
    moved = Scene(start=Start(x=2.0, y=-1.0, yaw_deg=45.0))
    assert "room" not in moved.to_dict() and Scene.from_json(moved.to_json()) == moved


def test_walls_enclose_the_inside_and_close_the_corners():
    room = Room(size_m=(4.0, 2.0), center=(1.0, 0.0), wall_thickness_m=0.2)
    assert room.bounds() == (-1.0, 3.0, -1.0, 1.0)
    assert room.outer_bounds() == (-1.2, 3.2, -1.2, 1.2)
    walls = room.walls()
    assert [w.name for w in walls] == list(WALL_NAMES)
    for wall in walls:
        lo = [c - s / 2 for c, s in zip(wall.center, wall.size, strict=True)]
        hi = [c + s / 2 for c, s in zip(wall.center, wall.size, strict=True)]
        assert lo[2] == 0.0 and hi[2] == pytest.approx(2.0)
        # Each wall touches the inside along one edge and spans the outer length.
        assert any(np.isclose(v, b) for v in (*lo[:2], *hi[:2]) for b in room.bounds()), wall.name
    assert walls[0].size[1] == pytest.approx(2.4) and walls[1].size[0] == pytest.approx(4.4)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"start": {"x": "1"}}, "start.x"),
        ({"start": {"yaw_deg": float("nan")}}, "start.yaw_deg"),
        ({"start": {"x": 60.0}}, "start.x"),
        ({"start": {"z": 0.0}}, "start.z"),
        ({"start": [0, 0, 0]}, "start"),
        ({"room": {"size_m": [-1.0, 4.0]}}, "room.size_m[0]"),
        ({"room": {"size_m": [8.0]}}, "room.size_m[1]"),
        ({"room": {"size_m": [41.0, 4.0]}}, "room.size_m[0]"),
        ({"room": {"center": [48.0, 0.0]}}, "room.size_m"),
        ({"room": {"wall_height_m": 0.0}}, "room.wall_height_m"),
        ({"room": {"wall_height_m": 6.0}}, "room.wall_height_m"),
        ({"room": {"wall_thickness_m": 11.0}}, "room.wall_thickness_m"),
        ({"room": {"colour": "red"}}, "room.colour"),
        ({"room": 5}, "room"),
        # A start outside the room, or whose footprint crosses a wall.
        ({"room": {"size_m": [3.0, 2.0]}, "start": {"x": 2.0}}, "start.x"),
        ({"room": {"size_m": [3.0, 2.0]}, "start": {"x": 1.35}}, "start.x"),
        ({"room": {"size_m": [3.0, 2.0]}, "start": {"y": 0.85}}, "start.y"),
        ({"room": {"size_m": [3.0, 2.0]}, "start": {"y": -0.8, "yaw_deg": 90}}, "start.y"),
        # An object outside the room.
        (
            {
                "room": {"size_m": [3.0, 2.0]},
                "objects": [{"kind": "sphere", "center": [1.6, 0], "radius": 0.1}],
            },
            "objects[0].center",
        ),
    ],
)
def test_bad_rooms_and_starts_give_one_line_naming_the_field(change, field):
    data = {"objects": [], **change}
    with pytest.raises(InputError) as caught:
        Scene.from_dict(data)
    assert caught.value.field == field
    assert "\n" not in str(caught.value)


def test_a_start_that_fits_only_unturned_is_refused_turned():
    room = Room(size_m=(3.0, 0.41))
    Scene(room=room, start=Start(x=0.0, y=0.0, yaw_deg=0.0))  # 0.38 m wide fits in 0.41 m
    with pytest.raises(InputError, match="footprint at yaw 90") as caught:
        Scene(room=room, start=Start(x=0.0, y=0.0, yaw_deg=90.0))  # 0.43 m long does not
    assert caught.value.field == "start.y"


def test_a_bad_room_file_names_the_field(tmp_path):
    path = tmp_path / "room.json"
    path.write_text(json.dumps({"objects": [], "room": {"size_m": [8, 0]}}))
    with pytest.raises(InputError, match=r"room\.size_m\[1\]: must be > 0"):
        load_scene(path)


def test_robot_corners_turn_with_the_start():
    corners = robot_corners(Start(x=1.0, y=2.0, yaw_deg=90.0))
    xs, ys = zip(*corners, strict=True)
    assert max(xs) - min(xs) == pytest.approx(ROBOT_FOOTPRINT_M[1])
    assert max(ys) - min(ys) == pytest.approx(ROBOT_FOOTPRINT_M[0])
    assert np.mean(xs) == pytest.approx(1.0) and np.mean(ys) == pytest.approx(2.0)


# -- physics ----------------------------------------------------------------------------------


@pytest.mark.parametrize("start", [Start(x=1.2, y=-0.7, yaw_deg=135.0), Start(yaw_deg=-90.0)])
def test_the_robot_starts_at_the_given_pose(start):
    world = World(Scene(start=start))
    world.settle()
    pose = world.pose()
    assert math.hypot(pose.x - start.x, pose.y - start.y) < 0.005
    assert abs((pose.yaw_deg - start.yaw_deg + 180) % 360 - 180) < 0.2
    assert abs(pose.roll_deg) < 0.5 and abs(pose.pitch_deg) < 0.5


def test_without_a_start_the_spec_is_the_old_one():
    # No start, no room: the spec is untouched (bit-identical episodes, tests/sim/test_reference).
    scene = Scene(objects=(Box(center=(1.0, 0.0), size=(0.3, 0.3, 0.3)),))
    robot, sim = RobotSpec(), SimConfig()
    spec = world_spec(scene, robot, sim)
    body = spec.body("robot")
    assert list(body.pos) == [0.0, 0.0, 0.0] and list(body.quat) == [1.0, 0.0, 0.0, 0.0]
    names = [g.name for g in spec.geoms]
    assert not any(name.startswith("wall") for name in names)


def test_walls_are_static_boxes_the_scanner_copy_sees_as_objects():
    world = World(Scene(room=SMALL, start=FACING_WALL))
    model = world.model
    for name in WALL_NAMES:
        geom = model.geom(name)
        assert geom.bodyid[0] == 0  # in the world body: static
        assert model.geom_type[geom.id] == 6  # mjGEOM_BOX
    frozen = StaticScene(world)
    names = [frozen.model.geom(g).name for g in range(frozen.model.ngeom)]
    assert set(WALL_NAMES) <= set(names)
    # The floor plus four walls: the four walls are the culled objects.
    assert len(frozen.centres) == 4 and frozen.plane


def test_the_walls_block_a_drive():
    world = World(Scene(room=SMALL, start=FACING_WALL))
    world.settle()
    forward = run_behaviour(world, 3)
    assert not forward.success
    assert forward.reason in ("blocked_drive", "short")
    assert forward.effect[0] < 0.55  # stopped at the wall, 0.5 m ahead
    # Without the room the same drive succeeds.
    open_floor = World(Scene(start=FACING_WALL))
    open_floor.settle()
    assert run_behaviour(open_floor, 3).success


@pytest.mark.parametrize("yaw", [0.0, 90.0])
def test_the_scanner_sees_the_wall_at_the_right_range(yaw):
    start = FACING_WALL if yaw == 0.0 else Start(x=0.0, y=1.0 - 0.215 - 0.5, yaw_deg=90.0)
    world = World(Scene(room=SMALL, start=start))
    world.settle()
    ranges = cast_rays(world, COARSE)
    origin, rotation = world.scan_frame()
    directions = unit_directions(COARSE, raw=True).reshape(-1, 3) @ rotation.T
    heading = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw)), 0.0])
    ray = int(np.argmax(directions @ heading))
    axis, face = (0, 1.5) if yaw == 0.0 else (1, 1.0)
    expected = (face - origin[axis]) / directions[ray, axis]
    assert ranges.reshape(-1)[ray] == pytest.approx(expected, abs=1e-6)
    assert 0.4 < expected < 0.7
    np.testing.assert_allclose(ranges, cast_rays(world, COARSE, method="plain"), atol=1e-9)


# -- pictures ---------------------------------------------------------------------------------


def test_the_top_view_draws_the_walls_the_room_bounds_and_the_robot_at_its_start():
    scene = room_scene()
    ax = Figure().add_subplot()
    draw_top_view(ax, scene)
    walls = [p for p in ax.patches if to_rgb(p.get_facecolor()) == to_rgb(WALL_COLOUR)]
    assert len(walls) == 4
    x0, x1, y0, y1 = scene.room.outer_bounds()
    assert ax.get_xlim()[0] < x0 and ax.get_xlim()[1] > x1
    assert ax.get_ylim()[0] < y0 and ax.get_ylim()[1] > y1
    assert ax.get_xlim()[1] - x1 < 0.5  # the room sets the view, not the robot-centred fan
    robot = [p for p in ax.patches if to_rgb(p.get_facecolor()) == to_rgb("#dddddd")]
    (body,) = robot
    expected = np.array(robot_corners(scene.start))
    for corner in expected:
        assert np.min(np.linalg.norm(body.get_corners() - corner, axis=1)) < 1e-9


def test_draw_path_colours_segments_by_event():
    xy = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.5], [1.0, 1.0]])
    ax = Figure().add_subplot()
    colours = {"success": "#2e9e44", "collision": "#d62728"}
    lines = draw_path(ax, xy, events=["success", "collision", "other"], colors=colours, legend=True)
    drawn = [tuple(c) for c in lines.get_colors()]
    assert drawn == [
        (*to_rgb("#2e9e44"), 1.0),
        (*to_rgb("#d62728"), 1.0),
        (*to_rgb("black"), 1.0),
    ]
    np.testing.assert_array_equal(lines.get_segments()[1], xy[1:3])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["success", "collision", "other"]
    with pytest.raises(ValueError, match="one per segment"):
        draw_path(ax, xy, events=["success"])
    with pytest.raises(ValueError, match=r"\(T, 2\)"):
        draw_path(ax, np.zeros((3, 3)))
