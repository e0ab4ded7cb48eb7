"""Pictures of scenes (afford.sim.plot), checked by what they hold: patches, lines and pixels."""

from __future__ import annotations

import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.image import imread

from afford.errors import InputError
from afford.sim.footprint import footprint_corners
from afford.sim.plot import (
    FAILURE_COLOUR,
    FILL,
    SUCCESS_COLOUR,
    draw_top_view,
    outcome_view,
    save_outcome_view,
    save_top_view,
    top_view,
)
from afford.sim.samplers import SAMPLERS, sample_scene
from afford.sim.scene import (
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

BOX = Box(center=(1.03, 0.47), size=(0.3, 0.2, 0.4), yaw_deg=30.0)


def patches_of(ax, kind: str) -> list:
    """The patches drawn in ``kind``'s colour (filled, or outlined for hatched boxes)."""
    colour = to_rgb(FILL[kind])
    return [
        p
        for p in ax.patches
        if (p.get_facecolor()[3] > 0 and to_rgb(p.get_facecolor()) == colour)
        or (p.get_facecolor()[3] == 0 and to_rgb(p.get_edgecolor()) == colour)
    ]


def axes_with(*objects) -> object:
    ax = Figure().add_subplot()
    draw_top_view(ax, Scene(objects=objects))
    return ax


@pytest.mark.parametrize(
    ("obj", "n_patches"),
    [
        (BOX, 1),
        (Sphere(center=(0.8, 0.2), radius=0.1), 1),
        (Cylinder(center=(0.8, 0.2), radius=0.1, length=0.4), 1),
        (Cylinder(center=(0.8, 0.2), radius=0.1, length=0.4, lying=True, axis_yaw_deg=20), 1),
        (Ramp(center=(1.2, 0.0), width=0.8, length=1.0, slope_deg=10), 1),
        (Gap(center=(1.2, 0.0), width=0.3, depth=0.3), 1),
        (HangingBox(center=(0.8, 0.0, 0.7), size=(0.1, 0.1, 0.1)), 1),
        (Table(center=(1.5, 0.0), height=0.7, top_size=(1.0, 0.6)), 5),
        (
            Table(
                center=(1.5, 0), height=0.72, top_size=(1, 0.6), leg_thickness=0.025, variant="iron"
            ),
            9,
        ),
        (Chair(center=(1.0, 0.5)), 6),
    ],
    ids=lambda v: getattr(v, "kind", str(v)),
)
def test_one_patch_per_object_or_part_and_one_for_the_robot(obj, n_patches):
    ax = axes_with(obj)
    assert len(patches_of(ax, obj.kind)) == n_patches
    assert len(ax.patches) == n_patches + 1  # and the robot's body


def test_a_box_is_drawn_at_its_footprint():
    ax = axes_with(BOX)
    (patch,) = patches_of(ax, "box")
    drawn = patch.get_corners()
    expected = np.array(footprint_corners(BOX))
    # The same four corners, whatever corner the rectangle starts from.
    for corner in expected:
        assert np.min(np.linalg.norm(drawn - corner, axis=1)) < 1e-9


def test_the_box_colours_the_pixels_where_it_stands():
    def render(scene: Scene) -> tuple[np.ndarray, Figure]:
        figure = top_view(scene)
        figure.canvas.draw()
        return np.asarray(figure.canvas.buffer_rgba())[..., :3].astype(int), figure

    pixels, figure = render(Scene(objects=(BOX,)))
    ax = figure.axes[0]
    x, y = ax.transData.transform(BOX.center)
    row, col = int(round(pixels.shape[0] - y)), int(round(x))
    brown = np.array(to_rgb(FILL["box"])) * 255
    # The box's colour blended over white at its alpha (0.85): far from white, near brown.
    assert np.abs(pixels[row, col] - (0.85 * brown + 0.15 * 255)).max() < 12
    # A quarter metre aside, outside the footprint: not the box's colour.
    x, y = ax.transData.transform((BOX.center[0], BOX.center[1] - 0.25))
    aside = pixels[int(round(pixels.shape[0] - y)), int(round(x))]
    assert np.abs(aside - (0.85 * brown + 0.15 * 255)).max() > 60
    # The box moved away: its old place (in the new plot's coordinates) is not brown.
    moved_box = Box(center=(1.03, -0.47), size=(0.3, 0.2, 0.4), yaw_deg=-30)
    moved, moved_figure = render(Scene(objects=(moved_box,)))
    x, y = moved_figure.axes[0].transData.transform(BOX.center)
    old_place = moved[int(round(moved.shape[0] - y)), int(round(x))]
    assert np.abs(old_place - (0.85 * brown + 0.15 * 255)).max() > 60


def test_trajectories_are_coloured_by_outcome():
    paths = [np.column_stack([np.linspace(0, 0.7, 5), np.full(5, 0.1 * i)]) for i in range(7)]
    outcomes = [True, False, True, True, False, False, True]
    ax = Figure().add_subplot()
    draw_top_view(ax, Scene(), trajectories=paths, outcomes=outcomes)
    colours = [line.get_color() for line in ax.lines]
    assert colours.count(SUCCESS_COLOUR) == 4 and colours.count(FAILURE_COLOUR) == 3
    green = [line for line in ax.lines if line.get_color() == SUCCESS_COLOUR]
    assert np.array_equal(green[1].get_xydata(), paths[2])


def test_outcome_view_titles_and_draws_the_seven_paths(tmp_path):
    behaviours = [
        SimpleNamespace(
            trajectory=np.column_stack([np.linspace(0, 0.7, 4), np.zeros(4), np.ones(4)]),
            success=i % 2 == 0,
        )
        for i in range(7)
    ]
    result = SimpleNamespace(behaviours=behaviours)
    figure = outcome_view(Scene(objects=(BOX,)), result)
    ax = figure.axes[0]
    assert ax.get_title() == "4 of 7 behaviours succeeded (green) / failed (red)"
    assert [line.get_color() for line in ax.lines].count(FAILURE_COLOUR) == 3
    path = save_outcome_view(Scene(objects=(BOX,)), result, tmp_path / "o.png")
    assert imread(path).std() > 0.05  # a picture, not a blank page


def test_saved_top_view_is_the_drawn_figure_and_refuses_to_overwrite(tmp_path):
    scene = sample_scene("clutter", seed=3)
    path = save_top_view(scene, tmp_path / "top.png", dpi=50)
    figure = top_view(scene)
    figure.set_dpi(50)
    figure.canvas.draw()
    drawn = np.asarray(figure.canvas.buffer_rgba()).astype(float) / 255
    saved = imread(path)
    assert saved.shape == drawn.shape and np.abs(saved - drawn).max() < 1e-6
    with pytest.raises(InputError, match="exists"):
        save_top_view(scene, path)
    for name in SAMPLERS:  # every sampler's scene draws, with its objects in it
        ax = Figure().add_subplot()
        objects = sample_scene(name, seed=1).objects
        draw_top_view(ax, sample_scene(name, seed=1))
        kinds = {o.kind for o in objects}
        assert all(patches_of(ax, kind) for kind in kinds), name


def test_drawing_touches_no_pyplot():
    code = (
        "import sys; from afford.sim.plot import top_view; from afford.sim.scene import Scene; "
        "top_view(Scene()); print('matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
