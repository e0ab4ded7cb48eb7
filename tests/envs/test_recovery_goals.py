"""In physics: a robot facing a corner escapes without repeating a failure; goals are reached
in an open room, not behind a wall, and a passage that only balls block is open to the learned
robots and closed to the avoider; the counts of failed moves and recoveries add up."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford.control.policies import make_controller
from afford.envs.metrics import summarise
from afford.envs.rollout import ControllerPolicy, run_navigation
from afford.envs.traverse import GOAL_RADIUS_M, RECOVERY_ACTION, TraverseEnv
from afford.errors import InputError
from afford.io.models import load_model
from afford.sim.occupancy import goal_shortest_path_m
from afford.sim.robot import RobotSpec
from afford.sim.room import Room, Start
from afford.sim.scene import Box, Scene, Sphere

# A 2 x 2 m room; the robot stands in its +x, +y corner, facing it, 0.42 m from both walls.
CORNER = Scene(room=Room(size_m=(2.0, 2.0)), start=Start(x=0.55, y=0.55, yaw_deg=45.0))
# A 4 x 3 m room with nothing in it.
OPEN = Scene(room=Room(size_m=(4.0, 3.0)), start=Start(x=-1.4, y=-0.8, yaw_deg=0.0))
OPEN_GOAL = (1.3, 0.9)
# The same room cut in two by a wall the robot cannot climb: the goal lies beyond it.
CUT = Scene(
    objects=(Box(center=(0.0, 0.0), size=(0.2, 3.0, 0.6)),),
    room=Room(size_m=(4.0, 3.0)),
    start=Start(x=-1.4, y=0.0, yaw_deg=0.0),
)
# A 1 m wide corridor that only balls block, the goal beyond them.
BALLS = Scene(
    objects=(Sphere(center=(-1.0, 0.0), radius=0.1), Sphere(center=(0.3, 0.1), radius=0.12)),
    room=Room(size_m=(5.0, 1.0)),
    start=Start(x=-2.0, y=0.0, yaw_deg=0.0),
)
BALLS_GOAL = (1.8, 0.0)


class NothingAfforded:
    """A stand-in model that affords nothing: every step is a recovery."""

    def predict_image(self, image, return_margins=False):
        return np.zeros(7, dtype=bool), np.full(7, -1.0)


def drive(scene, name, model=None, *, steps, goal=None, seed=0):
    controller = make_controller(name, seed=seed)
    env = TraverseEnv(scene=scene, max_steps=steps, actions="headings", goal=goal)
    policy = ControllerPolicy(controller, model if "prediction" in controller.needs else None)
    return env, run_navigation(env, policy, seed=seed)


@pytest.fixture(scope="module")
def model(quick_clutter_model):
    return load_model(quick_clutter_model)


@pytest.mark.parametrize("name", ["avoid", "aggressive"])
def test_a_robot_facing_a_corner_escapes_without_repeating_a_failure(name):
    _, run = drive(CORNER, name, NothingAfforded(), steps=8)
    recoveries = [r for r in run.steps if r.kind == "recovery"]
    assert recoveries, "facing the corner, nothing is usable"
    # It turned out of the corner: at some step it faced away from the walls it had faced.
    yaws = [r.end_pose[5] for r in run.steps]
    assert max(abs((yaw - 45.0 + 180.0) % 360.0 - 180.0) for yaw in yaws) > 90.0
    failed = [r for r in recoveries if not r.success]
    assert len(failed) <= 2, [(r.rotate_deg, r.drive_m, r.reason) for r in run.steps]
    # No failed escape is tried again from (about) where it failed.
    for k, first in enumerate(run.steps):
        if first.success:
            continue
        for later in run.steps[k + 1 :]:
            same_place = math.dist(later.start_pose[:2], first.start_pose[:2]) < 0.05
            same_yaw = abs((later.start_pose[5] - first.start_pose[5] + 180) % 360 - 180) < 3
            same_motion = (later.rotate_deg, later.drive_m) == (first.rotate_deg, first.drive_m)
            assert not (same_place and same_yaw and same_motion), (first.step, later.step)


def test_a_goal_in_an_open_room_is_reached_and_scored():
    env, run = drive(OPEN, "avoid", steps=20, goal=OPEN_GOAL)
    assert run.goal_reached and run.goal == OPEN_GOAL
    assert len(run.steps) < 20  # the run ended at the goal
    robot = RobotSpec()
    shortest = goal_shortest_path_m(OPEN, OPEN_GOAL, robot, env.goal_radius_m)
    straight = math.dist((OPEN.start.x, OPEN.start.y), OPEN_GOAL) - GOAL_RADIUS_M
    assert shortest == pytest.approx(straight, abs=0.1)
    summary = summarise(run, footprint_m=robot.footprint_m, shortest_path_m=shortest)
    assert summary["goal_reached"] is True and summary["steps_to_goal"] == len(run.steps)
    # The run ended at the goal, not because the robot tipped over or fell.
    assert summary["terminated"] is False and not run.terminated
    assert summary["path_length_m"] >= shortest
    assert 0.5 < summary["spl"] <= 1.0
    ends = np.concatenate([r.trajectory for r in run.steps])
    assert np.hypot(*(ends[:, :2] - OPEN_GOAL).T).min() <= GOAL_RADIUS_M


@pytest.mark.parametrize("name", ["avoid", "aggressive"])
def test_a_goal_behind_a_wall_is_not_reached(name, model):
    goal = (1.4, 0.0)
    env, run = drive(CUT, name, model, steps=8, goal=goal)
    assert not run.goal_reached
    assert goal_shortest_path_m(CUT, goal, RobotSpec(), env.goal_radius_m) is None
    summary = summarise(run, footprint_m=RobotSpec().footprint_m, shortest_path_m=None)
    assert summary["goal_reached"] is False and summary["steps_to_goal"] is None
    assert summary["spl"] is None


@pytest.mark.parametrize("name", ["aggressive", "cautious"])
def test_a_goal_behind_balls_is_reached_by_the_learned_robots(name, model):
    _, run = drive(BALLS, name, model, steps=12, goal=BALLS_GOAL)
    assert run.goal_reached, [(r.kind, r.rotate_deg, r.success) for r in run.steps]
    assert any(r.pushed for r in run.steps)


def test_a_goal_behind_balls_is_not_reached_by_the_avoider():
    _, run = drive(BALLS, "avoid", steps=12, goal=BALLS_GOAL)
    assert not run.goal_reached
    assert not any(r.pushed for r in run.steps)


def test_the_counts_split_failures_into_moves_and_recoveries_in_the_summary_and_info():
    env = TraverseEnv(scene=CORNER, max_steps=6, actions="headings")
    _, info = env.reset(seed=0)
    assert info["move_failures"] == 0 and info["recovery_failures"] == 0
    assert info["move_failures_per_100m"] is None
    # Forward into the corner (a move), then the recovery turn.
    for action in (3, 3, RECOVERY_ACTION):
        _, _, _, _, info = env.step(action)
    assert info["move_failures"] + info["recovery_failures"] <= 3
    assert info["move_failures"] >= 1  # the second drive into the corner cannot succeed
    _, run = drive(CORNER, "avoid", steps=6)
    summary = summarise(run, footprint_m=RobotSpec().footprint_m)
    failed = sum(not r.success for r in run.steps)
    assert summary["move_failures"] + summary["recovery_failures"] == failed
    assert summary["collisions"] == failed
    assert summary["recovery_failures"] == sum(
        not r.success for r in run.steps if r.kind == "recovery"
    )


@pytest.mark.parametrize(
    ("goal", "field"),
    [((1.0,), "goal"), (("a", "b"), "goal"), ((math.nan, 0.0), "goal"), ("1,2", "goal")],
)
def test_a_bad_goal_is_refused_naming_it(goal, field):
    with pytest.raises(InputError, match=field):
        TraverseEnv(scene=OPEN, goal=goal)
    env = TraverseEnv(scene=OPEN)
    with pytest.raises(InputError, match="options.goal"):
        env.reset(seed=0, options={"goal": goal})


def test_the_goal_s_bearing_and_distance_are_in_the_info():
    env = TraverseEnv(scene=OPEN, goal=OPEN_GOAL)
    _, info = env.reset(seed=0)
    dx, dy = OPEN_GOAL[0] - OPEN.start.x, OPEN_GOAL[1] - OPEN.start.y
    assert info["goal_distance_m"] == pytest.approx(math.hypot(dx, dy), abs=0.02)
    assert info["goal_bearing_deg"] == pytest.approx(math.degrees(math.atan2(dy, dx)), abs=1.0)
    assert info["goal_reached"] is False


def test_learning_while_driving_takes_each_executed_behaviour_as_an_example(model):
    from afford.learning.online import OnlineLearner

    learner = OnlineLearner(model)
    controller = make_controller("aggressive")
    env = TraverseEnv(scene=BALLS, max_steps=6, actions="headings")
    policy = ControllerPolicy(controller, model, learner=learner)
    assert policy.model is learner.model and learner.model is not model
    run = run_navigation(env, policy, seed=0)
    behaviours = sum(1 for r in run.steps[:-1] if r.kind == "behaviour")
    # Each behaviour's outcome is learned at the next decision (the last one's never is).
    assert learner.examples == behaviours
    assert 0 <= learner.updates <= learner.examples
    summary = summarise(run, footprint_m=RobotSpec().footprint_m)
    curve = summary["failure_curve"]
    assert sum(w["move_failures"] for w in curve) == summary["move_failures"]
    assert curve[0]["first_step"] == 0 and curve[-1]["last_step"] == len(run.steps) - 1


class Margins:
    """A stand-in model with fixed margins: positive (afforded) for all seven, surer ahead."""

    margins = np.array([0.2, 0.4, 1.5, 3.0, 1.5, 0.4, 0.2])

    def predict_image(self, image, return_margins=False):
        return self.margins > 0, self.margins.copy()


@pytest.mark.parametrize(("min_margin", "afforded"), [(0.0, 7), (1.0, 3), (2.0, 1), (5.0, 0)])
def test_a_margin_threshold_affords_only_what_the_model_is_surer_of(min_margin, afforded):
    controller = make_controller("aggressive", seed=0)
    env = TraverseEnv(scene=OPEN, max_steps=1, actions="headings")
    policy = ControllerPolicy(controller, Margins(), min_margin=min_margin)
    observation, info = env.reset(seed=0)
    policy(observation, info, recovery_deg=env.recovery_deg)
    assert int(np.sum(policy.last["afforded"])) == afforded
    assert policy.last["decision"].kind == ("recovery" if afforded == 0 else "behaviour")


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 21.0, -25, "1", True, None])
def test_a_bad_margin_threshold_is_refused_naming_it(bad):
    with pytest.raises(InputError, match="min_margin"):
        ControllerPolicy(make_controller("cautious", seed=0), Margins(), min_margin=bad)
