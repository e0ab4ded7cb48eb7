"""Hand-made rooms with known answers, in physics, driven by the quick clutter model (paper 5.5):
balls in a corridor (the affordance controllers push through, the obstacle avoider does not), a
box wall closing a corridor (nobody passes, and nobody fails the same way again without moving
away first), a table high enough to drive under straight ahead (aggressive goes under it), and
reproducible runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford.control.memory import FailureMemory
from afford.control.policies import make_controller
from afford.envs.rollout import ControllerPolicy, run_navigation
from afford.envs.traverse import TraverseEnv
from afford.io.models import load_model
from afford.sim.furniture import Table
from afford.sim.room import Room, Start
from afford.sim.scene import Box, Scene, Sphere

FIRST_BALL = Sphere(center=(-1.0, 0.0), radius=0.1)
SECOND_BALL = Sphere(center=(0.3, 0.1), radius=0.12)
# A 1 m wide corridor whose only obstacles are two balls.
BALLS = Scene(
    objects=(FIRST_BALL, SECOND_BALL),
    room=Room(size_m=(5.0, 1.0)),
    start=Start(x=-2.0, y=0.0, yaw_deg=0.0),
)
# The same corridor closed by a box wall 0.5 m high (the robot cannot climb it or pass beside it).
WALL = Box(center=(0.0, 0.0), size=(0.3, 1.0, 0.5))
CLOSED = Scene(objects=(WALL,), room=Room(size_m=(5.0, 1.0)), start=Start(x=-1.5, y=0.0))
# A 1 x 1 m table top 0.75 m high straight ahead: the robot (0.48 m with its scanner) fits under.
TABLE = Table(center=(0.0, 0.0), height=0.75, top_size=(1.0, 1.0))
UNDER_TABLE = Scene(objects=(TABLE,), room=Room(size_m=(5.0, 2.0)), start=Start(x=-1.5, y=0.0))


@pytest.fixture(scope="module")
def model(quick_clutter_model):
    return load_model(quick_clutter_model)


def drive(scene, name, model, *, steps, seed=0):
    controller = make_controller(name, seed=seed)
    oracle = "physics" in controller.needs
    env = TraverseEnv(scene=scene, max_steps=steps, actions="headings", oracle=oracle)
    policy = ControllerPolicy(controller, model if "prediction" in controller.needs else None)
    return run_navigation(env, policy, seed=seed)


def ticks(run):
    """Every control tick of the run: (T, 3) x, y (m), yaw (deg)."""
    return np.concatenate([r.trajectory for r in run.steps])


def heading_deg(record):
    """The world heading a step drove along (its start yaw plus its turn)."""
    return record.start_pose[5] + record.rotate_deg


def angle_between(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


# -- a corridor blocked only by balls ----------------------------------------------------------


@pytest.mark.parametrize("name", ["aggressive", "cautious"])
def test_the_affordance_controllers_push_through_a_corridor_of_balls(name, model):
    run = drive(BALLS, name, model, steps=5)
    reached = ticks(run)[:, 0].max()
    # Beyond where both balls stood, by more than half the robot's length (0.43 m).
    assert reached > SECOND_BALL.center[0] + 0.3, [r.end_pose[:2] for r in run.steps]
    first = np.asarray(run.final_objects["obj0_sphere"])
    # The first ball did not stay where it blocked the corridor: it was pushed out of the way.
    assert math.dist(first[:2], FIRST_BALL.center) > 0.5
    assert any(r.pushed for r in run.steps)


def test_the_obstacle_avoider_does_not_pass_a_corridor_of_balls(model):
    run = drive(BALLS, "avoid", model, steps=5)
    reached = ticks(run)[:, 0].max()
    # Its body centre never gets as far as the first ball's near side; nothing was pushed.
    assert reached < FIRST_BALL.center[0] - FIRST_BALL.radius
    assert not any(r.pushed for r in run.steps)
    for name, start in run.initial_objects.items():
        assert math.dist(run.final_objects[name][:2], start[:2]) < 0.05


# -- a corridor closed by a box wall ------------------------------------------------------------


@pytest.mark.parametrize("name", ["aggressive", "cautious", "avoid", "oracle", "random"])
def test_nobody_passes_a_box_wall(name, model):
    run = drive(CLOSED, name, model, steps=10)
    near_face = WALL.center[0] - WALL.size[0] / 2
    assert ticks(run)[:, 0].max() < near_face
    if name in ("aggressive", "cautious", "avoid", "oracle"):
        assert_no_repeated_failure(run)


def assert_no_repeated_failure(run):
    """No heading fails twice from about the same spot: once a drive along a heading failed,
    the robot does not drive along that heading (within the memory's tolerance) and fail again
    before it has moved more than the memory's radius from where the first failure stopped."""
    memory = FailureMemory()
    steps = run.steps
    for j, first in enumerate(steps):
        if first.success or first.drive_m <= 0:
            continue
        here = first.end_pose[:2]
        for later in steps[j + 1 :]:
            if math.dist(later.start_pose[:2], here) > memory.radius_m:
                break
            if later.success or later.drive_m <= 0:
                continue
            assert angle_between(heading_deg(later), heading_deg(first)) > (
                memory.heading_tolerance_deg
            ), (
                f"step {later.step} drove along {heading_deg(later):.1f} deg and failed from "
                f"{later.start_pose[:2]}, as step {first.step} had ({heading_deg(first):.1f} deg, "
                f"stopped at {here})"
            )
            if math.dist(later.end_pose[:2], here) > memory.radius_m:
                break


class FixedModel:
    """A stand-in for a learned model: the same predictions for every image."""

    def __init__(self, afforded):
        self.afforded = np.asarray(afforded, dtype=bool)

    def predict_image(self, image, return_margins=False):
        return self.afforded.copy(), np.where(self.afforded, 1.0, -1.0)


def decisions_after_failures(name, afforded, n=3, memory=None):
    """The controller's decisions when each motion it decides fails where it stands."""
    policy = ControllerPolicy(make_controller(name), FixedModel(afforded), memory=memory)
    policy.reset(0)
    image = np.full((360, 360), 8.0, dtype=np.float32)
    info = {"pose": [0.0, 0.0, 0.15, 0.0, 0.0, 0.0]}
    out = []
    for _ in range(n):
        policy(image, info, recovery_deg=140.0)
        decision = policy.last["decision"]
        out.append(decision)
        info = {
            "pose": [0.05, 0.0, 0.15, 0.0, 0.0, 0.0],
            "success": False,
            "rotate_deg": decision.rotate_deg,
            "drive_m": decision.drive_m,
        }
    return out


def test_a_failed_behaviour_is_not_tried_again_from_the_same_spot():
    # By heading alone, the failed behaviour is masked and its neighbour is tried next ...
    headings = FailureMemory(contact_radius_m=0.0)
    first, second, third = decisions_after_failures(
        "aggressive", [0, 0, 0, 1, 1, 0, 0], memory=headings
    )
    assert (first.behaviour, second.behaviour, third.kind) == (3, 4, "recovery")
    # ... and with the contact (the default), the neighbour would sweep the same spot too.
    first, second, _ = decisions_after_failures("aggressive", [0, 0, 0, 1, 1, 0, 0])
    assert (first.behaviour, second.kind) == (3, "recovery")
    first, second, _ = decisions_after_failures("cautious", [0, 0, 1, 1, 1, 0, 0])
    assert first.behaviour == 3 and second.kind == "recovery"


def test_a_failed_heading_between_two_behaviours_is_not_tried_again_from_the_same_spot():
    first, second, _ = decisions_after_failures("cautious", [0, 0, 0, 1, 1, 0, 0])
    assert first.kind == "heading" and first.rotate_deg == 10.0
    assert not (second.kind == "heading" and second.rotate_deg == 10.0)


# -- a table to drive under ---------------------------------------------------------------------


def test_aggressive_drives_under_a_high_table_and_beyond(model):
    run = drive(UNDER_TABLE, "aggressive", model, steps=4)
    path = ticks(run)
    half_x, half_y = TABLE.top_size[0] / 2, TABLE.top_size[1] / 2
    under = (np.abs(path[:, 0] - TABLE.center[0]) < half_x) & (
        np.abs(path[:, 1] - TABLE.center[1]) < half_y
    )
    assert under.any()
    # ... and out the other side: the whole body beyond the top's far edge.
    assert path[:, 0].max() > TABLE.center[0] + half_x + 0.43 / 2
    # Under the table nothing failed.
    assert all(r.success for r in run.steps if (np.abs(r.trajectory[:, 0]) < half_x).any())


# -- reproducibility and the loop's checks -------------------------------------------------------


def same_runs(a, b):
    assert len(a.steps) == len(b.steps)
    for x, y in zip(a.steps, b.steps, strict=True):
        assert x.as_dict() == y.as_dict()
        assert np.array_equal(x.trajectory, y.trajectory)
    assert a.final_objects.keys() == b.final_objects.keys()
    for name in a.final_objects:
        assert np.array_equal(a.final_objects[name], b.final_objects[name])


@pytest.mark.parametrize("name", ["aggressive", "random"])
def test_runs_are_reproducible_for_a_seed(name, model):
    # Pushing balls is the most chaotic physics there is here.
    controller = make_controller(name, seed=3)
    env = TraverseEnv(scene=BALLS, max_steps=4, actions="headings")
    policy = ControllerPolicy(controller, model if name == "aggressive" else None)
    first = run_navigation(env, policy, seed=3)
    again = run_navigation(env, policy, seed=3)  # the same env and policy, reused
    same_runs(first, again)
    fresh = drive(BALLS, name, model, steps=4, seed=3)
    same_runs(first, fresh)
    if name == "random":
        other = drive(BALLS, name, model, steps=4, seed=4)
        assert [r.rotate_deg for r in other.steps] != [r.rotate_deg for r in first.steps]


def test_run_navigation_refuses_environments_that_do_not_fit_the_controller(model):
    aggressive = ControllerPolicy(make_controller("aggressive"), model)
    with pytest.raises(ValueError, match="headings"):
        run_navigation(TraverseEnv(scene=CLOSED, max_steps=1), aggressive, seed=0)
    with pytest.raises(ValueError, match="recover"):
        env = TraverseEnv(scene=CLOSED, max_steps=1, actions="headings", recovery_deg=90.0)
        run_navigation(env, aggressive, seed=0)
    oracle = ControllerPolicy(make_controller("oracle"))
    with pytest.raises(ValueError, match="oracle=True"):
        run_navigation(TraverseEnv(scene=CLOSED, max_steps=1, actions="headings"), oracle, seed=0)
