"""Every sampler's scenes compile and step with no MuJoCo warning."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afford.sim.samplers import SAMPLERS, sample_scene
from afford.sim.scene import Chair, Ramp, Scene, Table
from afford.sim.world import World


def assert_no_warnings(world: World) -> None:
    counts = {
        mujoco.mjtWarning(i).name: int(world.data.warning[i].number)
        for i in range(int(mujoco.mjtWarning.mjNWARNING))
    }
    assert not any(counts.values()), counts
    assert np.all(np.isfinite(world.data.qpos)) and np.all(np.isfinite(world.data.qvel))


def step_driving(world: World, n_steps: int = 150) -> None:
    world.settle()
    world.set_wheel_speeds(0.5, 0.3)
    mujoco.mj_step(world.model, world.data, nstep=n_steps)


@pytest.mark.parametrize("sampler", sorted(SAMPLERS))
def test_every_sampler_compiles_and_steps_without_warnings(sampler):
    for seed in range(6):
        world = World(sample_scene(sampler, seed=seed))
        step_driving(world)
        assert_no_warnings(world)


def test_every_object_kind_at_once():
    scene = Scene.from_dict(
        {
            "objects": [
                {"kind": "box", "center": [1.0, 0.8], "size": [0.3, 0.3, 0.3], "yaw_deg": 10},
                {"kind": "sphere", "center": [0.6, -0.6], "radius": 0.1},
                {"kind": "cylinder", "center": [1.2, -0.2], "radius": 0.1, "length": 0.4},
                {
                    "kind": "cylinder",
                    "center": [0.7, 0.3],
                    "radius": 0.08,
                    "length": 0.5,
                    "lying": True,
                    "axis_yaw_deg": 30,
                },
                {
                    "kind": "ramp",
                    "center": [2.0, -1.0],
                    "width": 0.6,
                    "length": 0.8,
                    "slope_deg": 15,
                },
                {"kind": "gap", "center": [3.0, 0.0], "width": 0.2, "depth": 0.3},
                {"kind": "hanging_box", "center": [0.9, 0.0, 0.8], "size": [0.1, 0.1, 0.1]},
                {
                    "kind": "table",
                    "center": [2.0, 1.5],
                    "height": 0.6,
                    "top_size": [0.8, 0.6],
                    "variant": "iron",
                },
                {"kind": "chair", "center": [-1.0, 1.0]},
            ]
        }
    )
    world = World(scene)
    step_driving(world)
    assert_no_warnings(world)


def test_composite_objects_become_their_parts():
    table = Table(center=(1.5, 0.0), height=0.7, top_size=(0.8, 0.6), variant="iron")
    world = World(Scene(objects=(table, Chair(center=(-1.0, 0.0)))))
    names = {world.model.geom(i).name for i in range(world.model.ngeom)}
    assert {f"obj0_table_{p.name}" for p in table.parts()} <= names
    assert any(name.startswith("obj1_chair_") for name in names)


def test_nearly_flat_ramp_is_still_a_valid_hull():
    world = World(Scene(objects=(Ramp(center=(1.0, 0.0), width=0.5, length=0.5, slope_deg=1e-6),)))
    step_driving(world, 20)
    assert_no_warnings(world)
