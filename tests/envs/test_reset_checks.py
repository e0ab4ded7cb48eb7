"""A reset that raises leaves the env usable (issue 27, cause G).

Gymnasium's passive env checker wrapped the first reset and step: a first reset that raised (a
bad option) left it half set up, and every later step raised a TypeError after the step had
run. The env is registered without it and checks reset's arguments itself, before any state
changes; gymnasium's own check_env still passes (tests/envs/test_traverse.py).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import afford  # noqa: F401 - registers afford/Traverse-v0
from afford.envs import ENV_ID
from afford.errors import InputError
from afford.sim.room import Room, Start
from afford.sim.scene import Box, Scene

# A 3 x 1.5 m room, a box wall 0.65 m ahead: small, and every motion ends quickly.
WALLED = Scene(
    objects=(Box(center=(0.0, 0.0), size=(0.3, 1.5, 0.5)),),
    room=Room(size_m=(3.0, 1.5)),
    start=Start(x=-0.8, y=0.0, yaw_deg=0.0),
)

BAD_RESETS = {
    "unknown option": ({"options": {"bogus": 1}}, "options: unknown reset option"),
    "options not a mapping": ({"options": 5}, "options: must be a mapping"),
    "goal of one number": ({"options": {"goal": 1.5}}, "options.goal"),
    "scene not a scene": ({"options": {"scene": "office"}}, "options.scene"),
    "negative seed": ({"seed": -1}, "seed: must be None or an integer >= 0"),
    "seed a string": ({"seed": "0"}, "seed"),
}


def test_the_env_is_registered_without_the_passive_checker():
    assert gym.spec(ENV_ID).disable_env_checker is True
    env = gym.make(ENV_ID, scene=WALLED, max_steps=2)
    assert "PassiveEnvChecker" not in str(env)


@pytest.mark.parametrize("bad, message", BAD_RESETS.values(), ids=BAD_RESETS.keys())
def test_a_first_reset_that_raises_leaves_the_env_usable(bad, message):
    env = gym.make(ENV_ID, scene=WALLED, max_steps=2)
    with pytest.raises(InputError, match=message):
        env.reset(**bad)
    # Not reset yet: said so, nothing run (OrderEnforcing counts the failed reset as one, so
    # the env's own check answers).
    with pytest.raises((RuntimeError, gym.error.ResetNeeded), match="reset"):
        env.step(3)
    obs, info = env.reset(seed=0)
    assert obs.shape == (360, 360) and info["pose"]
    for _ in range(2):
        result = env.step(3)
        assert len(result) == 5 and isinstance(result[1], float)


def test_a_reset_that_raises_mid_episode_leaves_the_episode_as_it_was():
    env = gym.make(ENV_ID, scene=WALLED, max_steps=5)
    env.reset(seed=1)
    env.step(3)
    inner = env.unwrapped
    sim, steps, scene = inner.sim, inner.steps, inner.scene
    state = inner.np_random.bit_generator.state
    with pytest.raises(InputError, match="unknown reset option"):
        env.reset(seed=2, options={"bogus": 1})
    assert (inner.sim, inner.steps, inner.scene) == (sim, steps, scene)
    assert inner.np_random.bit_generator.state == state  # not reseeded by the failed reset
    _, _, _, _, info = env.step(3)
    assert inner.steps == steps + 1 and np.isfinite(info["pose"]).all()
