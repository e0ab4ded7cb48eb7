"""TraverseEnv as a Gymnasium environment: the checker, registration, seeding, the observation,
reward, termination, rendering, argument checks and the oracle's truth (hand-made small rooms)."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from afford.behaviours import N_BEHAVIOURS
from afford.envs.traverse import RECOVERY_ACTION, TraverseEnv
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.sim.room import Room, Start
from afford.sim.scene import Box, Gap, Scene, Sphere

FORWARD = 3
# A 3 x 1.5 m room, a box wall across it 0.65 m ahead of the robot: every behaviour is blocked.
WALLED = Scene(
    objects=(Box(center=(0.0, 0.0), size=(0.3, 1.5, 0.5)),),
    room=Room(size_m=(3.0, 1.5)),
    start=Start(x=-0.8, y=0.0, yaw_deg=0.0),
)
# A 4 x 2 m room with a ball ahead and room to drive: physics with a free object in it.
BALL_ROOM = Scene(
    objects=(Sphere(center=(0.2, 0.1), radius=0.12),),
    room=Room(size_m=(4.0, 2.0)),
    start=Start(x=-1.2, y=0.0, yaw_deg=0.0),
)
# No room: a box ahead on the right blocks the right turns; forward and the left turns are free.
BLOCKED_RIGHT = Scene(objects=(Box(center=(0.45, -0.55), size=(0.5, 0.5, 0.5)),))


def checked(env):
    """Run the checker, failing on any warning but the one about a missing spec (an env made
    without gymnasium.make has none: the make test covers that path)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    other = [str(w.message) for w in caught if "spec" not in str(w.message)]
    assert other == []


@pytest.mark.parametrize("actions", ["behaviours", "headings"])
def test_check_env_passes_in_both_action_modes(actions):
    env = TraverseEnv(scene=WALLED, max_steps=3, actions=actions, render_mode="rgb_array")
    assert env.action_space == gym.spaces.Discrete(7 if actions == "behaviours" else 21)
    checked(env)


def test_check_env_passes_in_the_default_office_room():
    checked(TraverseEnv(max_steps=2))


def test_gymnasium_make_works_after_import_afford_in_a_fresh_interpreter():
    code = (
        "import sys, gymnasium, afford\n"
        "assert 'afford.envs.traverse' not in sys.modules  # made lazily\n"
        "env = gymnasium.make('afford/Traverse-v0', max_steps=2, render_mode='rgb_array')\n"
        "obs, info = env.reset(seed=0)\n"
        "_, _, _, truncated, _ = env.step(3)\n"
        "_, _, _, truncated, _ = env.step(3)\n"
        "print(env.spec.id, obs.shape, obs.dtype, type(env.unwrapped).__name__, truncated,\n"
        "      env.render().shape)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    words = done.stdout.split()
    assert words[:5] == ["afford/Traverse-v0", "(360,", "360)", "float32", "TraverseEnv"]
    # Truncated after the two steps (unless the robot fell in between: then terminated).
    assert words[5] in ("True", "False")
    assert words[-1] == "3)"


def steps_of(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [(obs, info["pose"])]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, terminated, truncated, info["pose"], info["reason"]))
    return out


def same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x[0], y[0])
        assert x[1:] == y[1:]


def test_reset_with_a_seed_is_reproducible_step_for_step():
    env = TraverseEnv(scene=BALL_ROOM, max_steps=5)
    actions = [FORWARD, FORWARD, 4, 2]
    first = steps_of(env, 7, actions)
    # A fresh environment with the same seed, and the same one again after other steps.
    same(first, steps_of(TraverseEnv(scene=BALL_ROOM, max_steps=5), 7, actions))
    same(first, steps_of(env, 7, actions))
    # The scanner's noise follows the seed: another seed, other scans from the same start.
    other = steps_of(env, 8, [])
    assert not np.array_equal(first[0][0], other[0][0])


def test_different_seeds_draw_different_office_rooms_the_same_seed_the_same():
    env = TraverseEnv(max_steps=1)
    _, one = env.reset(seed=1)
    _, again = env.reset(seed=1)
    _, two = env.reset(seed=2)
    assert one["scene"] == again["scene"]
    assert one["scene"] != two["scene"]
    assert one["scene"].room is not None and one["scene"].sampler == "office"


def test_observation_is_finite_float32_in_the_box_and_no_return_is_the_maximum_range():
    # No room: the rays above the horizon return nothing.
    env = TraverseEnv(scene=Scene(objects=(BLOCKED_RIGHT.objects[0],)), max_steps=2)
    obs, _ = env.reset(seed=0)
    max_range = ScannerSpec().max_range_m
    assert obs.dtype == np.float32 and obs.shape == (360, 360)
    assert np.isfinite(obs).all()
    assert env.observation_space.contains(obs)
    assert env.observation_space.high.max() == max_range
    no_return = obs == np.float32(max_range)
    # Both kinds of pixel: the floor and the box return, the sky does not.
    assert 0.2 < no_return.mean() < 0.8
    assert (obs[~no_return] < max_range).all() and (obs[~no_return] > 0).all()
    obs, *_ = env.step(FORWARD)
    assert np.isfinite(obs).all() and env.observation_space.contains(obs)


def test_reward_is_progress_minus_the_penalty_on_a_failure():
    env = TraverseEnv(scene=WALLED, max_steps=5, failure_penalty=0.5)
    _, info = env.reset(seed=0)
    start = info["pose"]
    _, reward, terminated, truncated, info = env.step(FORWARD)
    assert not info["success"] and info["reason"].startswith("blocked")
    assert not terminated and not truncated
    end = info["pose"]
    progress = math.hypot(end[0] - start[0], end[1] - start[1])
    # It drove up to the wall before it was stopped: some progress, less than the 0.70 m.
    assert 0.1 < progress < 0.6
    assert reward == pytest.approx(progress - 0.5, abs=1e-9)
    # Again, from against the wall: no progress, the whole penalty.
    _, reward, *_ = env.step(FORWARD)
    assert reward == pytest.approx(-0.5, abs=0.02)


def test_reward_of_a_free_drive_is_its_progress_and_a_turn_in_place_earns_nothing():
    env = TraverseEnv(scene=BALL_ROOM, max_steps=5, actions="headings")
    env.reset(seed=0)
    _, reward, _, _, info = env.step(2)  # behaviour 2: turn -20 deg, away from the ball
    assert info["success"]
    assert reward == pytest.approx(0.70, abs=0.05)
    _, reward, _, _, info = env.step(RECOVERY_ACTION)
    assert info["success"] and info["drive_m"] == 0.0 and info["rotate_deg"] == env.recovery_deg
    assert reward == 0.0


def test_truncated_comes_at_max_steps():
    env = TraverseEnv(scene=BALL_ROOM, max_steps=2, actions="headings")
    env.reset(seed=0)
    *_, terminated, truncated, _ = env.step(RECOVERY_ACTION)
    assert not terminated and not truncated
    *_, terminated, truncated, _ = env.step(RECOVERY_ACTION)
    assert not terminated and truncated
    # A reset starts the count again.
    env.reset(seed=0)
    *_, truncated, _ = env.step(RECOVERY_ACTION)
    assert not truncated


def test_terminated_on_a_fall_and_no_step_after_it():
    gap = Scene(
        objects=(Gap(center=(0.0, 0.0), width=0.5, depth=0.4),),
        room=Room(size_m=(3.0, 1.5)),
        start=Start(x=-0.6, y=0.0, yaw_deg=0.0),
    )
    env = TraverseEnv(scene=gap, max_steps=1, oracle=True)
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(FORWARD)
    assert info["reason"] == "fell" and terminated
    # Terminated wins over truncated at the last step; no oracle tries from a fallen robot.
    assert not truncated and "truly_afforded" not in info
    assert reward < 0
    with pytest.raises(RuntimeError):
        env.step(FORWARD)


def test_render_gives_an_rgb_top_view():
    env = TraverseEnv(scene=BALL_ROOM, max_steps=3, render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render()
    assert before.ndim == 3 and before.shape[2] == 3 and before.dtype == np.uint8
    assert before.shape[0] > 100 and before.shape[1] > 100
    env.step(FORWARD)
    after = env.render()
    # The path so far is drawn: the picture changed.
    assert after.shape == before.shape and not np.array_equal(after, before)
    assert TraverseEnv(scene=BALL_ROOM, max_steps=3).render() is None


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"actions": "wheels"}, "actions"),
        ({"max_steps": 0}, "max_steps"),
        ({"max_steps": 2.5}, "max_steps"),
        ({"max_steps": True}, "max_steps"),
        ({"recovery_deg": 0.0}, "recovery_deg"),
        ({"recovery_deg": 200.0}, "recovery_deg"),
        ({"recovery_deg": "140"}, "recovery_deg"),
        ({"recovery_deg": float("nan")}, "recovery_deg"),
        ({"failure_penalty": -1.0}, "failure_penalty"),
        ({"failure_penalty": "1"}, "failure_penalty"),
        ({"failure_penalty": float("inf")}, "failure_penalty"),
        ({"render_mode": "human"}, "render_mode"),
        ({"scene": "room.json"}, "scene"),
        ({"room_params": {"no_such_parameter": 1}}, "room_params.no_such_parameter"),
        ({"room_params": [1, 2]}, "room_params"),
        ({"scene": WALLED, "room_params": {}}, "room_params"),
    ],
)
def test_bad_constructor_arguments_raise_input_error_naming_the_field(kwargs, field):
    with pytest.raises(InputError) as caught:
        TraverseEnv(**kwargs)
    assert caught.value.field == field
    assert field.split(".")[0] in str(caught.value)


def test_bad_reset_options_and_actions():
    env = TraverseEnv(scene=WALLED, max_steps=2)
    with pytest.raises(InputError) as caught:
        env.reset(seed=0, options={"scene": {"objects": []}})
    assert caught.value.field == "options.scene"
    with pytest.raises(InputError) as caught:
        env.reset(seed=0, options={"start": (0, 0)})
    assert caught.value.field == "options"
    with pytest.raises(RuntimeError, match="reset"):
        env.step(FORWARD)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in"):
        env.step(N_BEHAVIOURS)  # the behaviours space has 7 actions


def test_reset_options_scene_replaces_the_fixed_one():
    env = TraverseEnv(scene=WALLED, max_steps=2)
    _, info = env.reset(seed=0, options={"scene": BALL_ROOM})
    assert info["scene"] == BALL_ROOM and env.scene == BALL_ROOM
    _, info = env.reset(seed=0)
    assert info["scene"] == WALLED


def test_the_oracle_tells_what_each_behaviour_does_in_physics_without_changing_the_run():
    oracle = TraverseEnv(scene=BLOCKED_RIGHT, max_steps=3, oracle=True)
    _, info = oracle.reset(seed=0)
    truly = np.asarray(info["truly_afforded"])
    assert truly.shape == (N_BEHAVIOURS,) and truly.dtype == bool
    # The right turns run into the box; forward and the left turns are free.
    assert not truly[:2].any() and truly[FORWARD:].all()
    # Its answer is what executing each behaviour from there does.
    for index in (0, 1, FORWARD, 6):
        oracle.reset(seed=0)
        assert oracle.step(index)[4]["success"] == truly[index]
    # Trying them leaves the run as it was (state restored exactly, no noise drawn).
    plain = TraverseEnv(scene=BLOCKED_RIGHT, max_steps=3)
    a = steps_of(oracle, 3, [FORWARD, 5])
    b = steps_of(plain, 3, [FORWARD, 5])
    same(a, b)
    _, _, _, _, info = oracle.step(FORWARD)
    assert "truly_afforded" in info and len(info["truly_afforded"]) == N_BEHAVIOURS
