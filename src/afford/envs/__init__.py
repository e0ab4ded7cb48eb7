"""afford.envs: the robot in a room as a Gymnasium environment, and navigation runs on it.

- :mod:`~afford.envs.traverse`: :class:`TraverseEnv`, registered as ``afford/Traverse-v0``
  (``gymnasium.make("afford/Traverse-v0")`` works after ``import afford``);
- :mod:`~afford.envs.rollout`: the controllers of :mod:`afford.control` as policies on it, and
  :func:`run_navigation`, which records every step;
- :mod:`~afford.envs.metrics`: what a run achieved (distance, collisions, pushes, coverage);
- :mod:`~afford.envs.plot`: top views of runs and range images of marked situations.

Unlike :mod:`afford.control`, this package simulates, so it imports MuJoCo.
"""

from afford.envs.traverse import TraverseEnv

ENV_ID = "afford/Traverse-v0"

__all__ = ["ENV_ID", "TraverseEnv"]
