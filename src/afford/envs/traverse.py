"""``TraverseEnv``: the robot in a room as a Gymnasium environment (paper 5.5).

One step: the agent picks a motion, the simulated robot executes it under the same physics as in
exploration (:class:`afford.sim.navigation.NavigationSim`), and the next observation is the
scan from where it ended. Objects the robot pushed stay where they went.

Observation
    The 360 x 360 down-scaled range image in metres, float32, in ``Box(0, max_range_m)``. Every
    pixel is finite: a pixel with no return holds exactly ``max_range_m`` (8 m by default), as
    in the datasets and as the learned models expect.
Action
    ``actions="behaviours"`` (the default): ``Discrete(7)``, behaviour ``i`` rotates
    ``(i - 3) * 20`` deg in place (positive = left) and drives 0.70 m.
    ``actions="headings"``: ``Discrete(21)``: 0..6 the seven behaviours, 7..12 the headings
    half way between neighbours (-50, -30, -10, +10, +30, +50 deg, then 0.70 m: where the
    cautious architecture of Figure 10b may head), 13..20 the recovery's escapes
    (:func:`afford.control.recovery.escape_motions`: 13 the turn in place by ``recovery_deg``,
    14 the same turn the other way, 15..18 turns of 100 and 60 deg, 19 a back-off of
    ``backoff_m`` straight backwards, 20 a creep of ``backoff_m`` straight ahead).
Reward
    Progress with a penalty for failure: the planar distance from the start to the end of the
    step (m), minus ``failure_penalty`` when the motion failed in physics (blocked, tipped,
    fell, short of its target or off its line). A turn in place or a back-off earns nothing
    (0, or minus the penalty if it failed), whatever its skid shifted the body. With a goal,
    the progress is how much nearer the goal the step ended (negative when farther), and
    reaching it earns ``goal_reward``.
Termination
    ``terminated`` when the robot tipped over or fell, or came within ``goal_radius_m`` of the
    goal; ``truncated`` after ``max_steps`` steps.
Info
    ``pose`` (x, y, z m; roll, pitch, yaw deg), ``success``, ``reason``, ``distance_m`` (path
    length), ``pushed`` (free objects moved > 5 cm in the step), ``rotate_deg``, ``drive_m``,
    ``scene`` (the room); the run's counts so far: ``move_failures`` (behaviours and headings
    that failed in physics), ``recovery_failures`` (escapes that failed), ``travelled_m`` (the
    path length of the forward drives) and both counts per 100 m of it
    (``move_failures_per_100m``, ``recovery_failures_per_100m``, None before any travel);
    with a goal ``goal`` (x, y m), ``goal_distance_m``, ``goal_bearing_deg`` (body frame,
    positive = left) and ``goal_reached``; with ``oracle=True`` ``truly_afforded``: each of the
    seven behaviours tried in physics from the new state (the state restored after).
Seeding
    ``reset(seed=s)`` draws the room (``office`` sampler, unless a scene was given, here or in
    ``options={"scene": ...}``) and the scanner's noise from ``s``: the same seed gives the same
    episode, step for step. ``options={"goal": (x, y)}`` sets a goal for the episode (or
    ``None`` for none), overriding the constructor's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, N_BEHAVIOURS
from afford.control.policies import RECOVERY_DEG
from afford.control.recovery import BACKOFF_M, N_ESCAPES, check_backoff, escape_motions
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.sim.robot import RobotSpec
from afford.sim.settings import SimConfig

__all__ = [
    "ACTION_MODES",
    "GOAL_RADIUS_M",
    "HEADING_ACTIONS_DEG",
    "RECOVERY_ACTION",
    "TraverseEnv",
    "action_motion",
    "check_goal",
    "motion_action",
]

#: The action spaces an environment can have.
ACTION_MODES = ("behaviours", "headings")
#: Headings of the ``"headings"`` actions 7..12: half way between neighbouring behaviours.
HEADING_ACTIONS_DEG: tuple[float, ...] = tuple(
    (a + b) / 2 for a, b in zip(BEHAVIOUR_ANGLES_DEG, BEHAVIOUR_ANGLES_DEG[1:], strict=False)
)
#: The ``"headings"`` action that turns in place by ``recovery_deg`` (the recovery's first
#: escape; the other escapes follow it).
RECOVERY_ACTION = N_BEHAVIOURS + len(HEADING_ACTIONS_DEG)
#: A goal is reached when the body centre comes this near it (m): about the robot's half
#: length plus the drive's end error.
GOAL_RADIUS_M = 0.35
#: Default turn in place of the recovery action (deg, left): the controllers' recovery
#: (:data:`afford.control.policies.RECOVERY_DEG`, its reasons in docs/navigation.md).
DEFAULT_RECOVERY_DEG = RECOVERY_DEG


def action_motion(
    action: int,
    *,
    actions: str,
    recovery_deg: float,
    drive_m: float,
    backoff_m: float = BACKOFF_M,
) -> tuple[float, float]:
    """``(rotate_deg, drive_m)`` of ``action`` in the action space ``actions``."""
    action = int(action)
    if 0 <= action < N_BEHAVIOURS:
        return BEHAVIOUR_ANGLES_DEG[action], drive_m
    if actions == "headings" and action >= 0:
        if action < RECOVERY_ACTION:
            return HEADING_ACTIONS_DEG[action - N_BEHAVIOURS], drive_m
        if action < RECOVERY_ACTION + N_ESCAPES:
            return escape_motions(recovery_deg, backoff_m)[action - RECOVERY_ACTION]
    raise ValueError(f"action {action} is not in the {actions!r} action space")


def motion_action(
    rotate_deg: float, drive_m: float, *, recovery_deg: float, backoff_m: float = BACKOFF_M
) -> int:
    """The ``"headings"`` action of a motion (the inverse of :func:`action_motion`; a motion
    two escapes share maps to the first).

    Raises
    ------
    ValueError
        If no action of the space makes that motion.
    """
    # The escapes first: the creep drives straight ahead like behaviour 3, only shorter.
    for index, (rotate, drive) in enumerate(escape_motions(recovery_deg, backoff_m)):
        if math.isclose(rotate_deg, rotate, abs_tol=1e-9) and math.isclose(
            drive_m, drive, abs_tol=1e-9
        ):
            return RECOVERY_ACTION + index
    if drive_m > 0.0:
        for index, angle in enumerate(BEHAVIOUR_ANGLES_DEG):
            if math.isclose(rotate_deg, angle, abs_tol=1e-9):
                return index
        for index, angle in enumerate(HEADING_ACTIONS_DEG):
            if math.isclose(rotate_deg, angle, abs_tol=1e-9):
                return N_BEHAVIOURS + index
    raise ValueError(f"no action rotates {rotate_deg} deg and drives {drive_m} m")


class TraverseEnv(gym.Env):
    """The robot among office furniture, acting with the move behaviours (see the module).

    Parameters
    ----------
    scene : afford.sim.scene.Scene, optional
        A fixed room (or any scene). Default: a new ``office`` room per reset, drawn from the
        reset's seed.
    room_params : mapping, optional
        Parameters of the ``office`` sampler (``afford scene --sampler office``).
    max_steps : int
        Steps before ``truncated`` (200, as the paper-scale navigation runs).
    actions : {"behaviours", "headings"}
        The action space (see the module).
    recovery_deg : float
        The recovery action's turn in place (``"headings"`` only).
    backoff_m : float
        The back-off escape's distance (m, driven backwards; ``"headings"`` only).
    goal : (x, y) or None
        A goal in the room's frame (m): the episode ends when the robot comes within
        ``goal_radius_m`` of it (``options={"goal": ...}`` sets one per reset).
    goal_radius_m : float
        How near the goal counts as reached (m).
    goal_reward : float
        Added to the reward of the step that reaches the goal.
    failure_penalty : float
        Subtracted from the reward of a failed motion.
    oracle : bool
        Also try the seven behaviours in physics after every step (``info["truly_afforded"]``;
        costs seven behaviours of physics per step).
    robot, scanner, sim : optional
        The robot body, scanner and simulator settings (the paper's by default).
    render_mode : {"rgb_array"} or None
        ``"rgb_array"``: :meth:`render` returns the room's top view with the path so far.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        *,
        scene: Any = None,
        room_params: Mapping[str, Any] | None = None,
        max_steps: int = 200,
        actions: str = "behaviours",
        recovery_deg: float = DEFAULT_RECOVERY_DEG,
        backoff_m: float = BACKOFF_M,
        goal: Any = None,
        goal_radius_m: float = GOAL_RADIUS_M,
        goal_reward: float = 10.0,
        failure_penalty: float = 1.0,
        oracle: bool = False,
        robot: RobotSpec | None = None,
        scanner: ScannerSpec | None = None,
        sim: SimConfig | None = None,
        render_mode: str | None = None,
    ) -> None:
        if actions not in ACTION_MODES:
            raise InputError("actions", actions, f"must be one of {', '.join(ACTION_MODES)}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise InputError("max_steps", max_steps, "must be a whole number >= 1")
        if not (_is_real(recovery_deg) and 0 < abs(recovery_deg) <= 180):
            raise InputError("recovery_deg", recovery_deg, "must be a number in [-180, 180], not 0")
        if not (_is_real(failure_penalty) and failure_penalty >= 0):
            raise InputError("failure_penalty", failure_penalty, "must be a number >= 0")
        if not (_is_real(goal_radius_m) and goal_radius_m > 0):
            raise InputError("goal_radius_m", goal_radius_m, "must be a distance > 0 m")
        if not (_is_real(goal_reward) and goal_reward >= 0):
            raise InputError("goal_reward", goal_reward, "must be a number >= 0")
        self.backoff_m = check_backoff(backoff_m)
        self.goal = check_goal(goal, "goal")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError("render_mode", render_mode, "must be 'rgb_array' or None")
        _check_scene(scene, "scene")
        if room_params is not None:
            if scene is not None:
                # The sampler is never used with a fixed scene: the parameters would be lost.
                raise InputError("room_params", room_params, "applies to office rooms, not a scene")
            _check_room_params(room_params)
        self.fixed_scene = scene
        self.room_params = dict(room_params) if room_params is not None else None
        self.max_steps = max_steps
        self.actions = actions
        self.recovery_deg = float(recovery_deg)
        self.failure_penalty = float(failure_penalty)
        self.goal_radius_m = float(goal_radius_m)
        self.goal_reward = float(goal_reward)
        self.oracle = bool(oracle)
        self.robot = robot or RobotSpec()
        self.scanner = scanner or ScannerSpec()
        self.sim_config = sim or SimConfig()
        self.render_mode = render_mode
        self.drive_m = float(self.sim_config.drive_distance_m)
        n_actions = N_BEHAVIOURS if actions == "behaviours" else RECOVERY_ACTION + N_ESCAPES
        self.action_space = gym.spaces.Discrete(n_actions)
        self.observation_space = gym.spaces.Box(
            low=0.0,
            high=float(self.scanner.max_range_m),
            shape=tuple(self.scanner.image_shape),
            dtype=np.float32,
        )
        #: The running simulation (:class:`afford.sim.navigation.NavigationSim`), after reset.
        self.sim = None
        self.scene = None
        self.steps = 0
        self.path: list[np.ndarray] = []
        #: The episode's goal (x, y m) or None, and its counts (see the module's Info).
        self.episode_goal: tuple[float, float] | None = None
        self.counts: dict[str, float] = {}

    # -- the Gymnasium API ------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        from afford.sim.navigation import NavigationSim
        from afford.sim.samplers import sample_scene

        # Every argument is checked before anything changes: a reset that raises leaves the
        # env as it was (not reset yet, or its episode going on), never half set up.
        goal, scene = self._check_reset(seed, options)
        super().reset(seed=seed)
        # Two independent streams from the one seed: the room and the scanner's noise.
        room_seed, noise_seed = (int(v) for v in self.np_random.integers(0, 2**63, size=2))
        if scene is None:
            scene = sample_scene("office", seed=room_seed, params=self.room_params)
        sim = NavigationSim(
            scene, robot=self.robot, scanner=self.scanner, sim=self.sim_config, seed=noise_seed
        )
        self.scene, self.sim = scene, sim
        self.steps = 0
        self.episode_goal = goal
        self.counts = {"move_failures": 0, "recovery_failures": 0, "travelled_m": 0.0}
        pose = self.sim.pose()
        self.path = [np.array([[pose.x, pose.y, pose.yaw_deg]])]
        info = {"pose": _pose_list(pose), "scene": scene, **self._counts_info()}
        info.update(self._goal_info(pose))
        if self.oracle:
            info["truly_afforded"] = self.sim.try_behaviours()
        return self.sim.scan(), info

    def _check_reset(self, seed: Any, options: Any) -> tuple[Any, Any]:
        """The episode's goal and fixed scene (None: draw a room) from reset's arguments.

        Raises
        ------
        InputError
            ``seed`` not None or an integer >= 0; ``options`` not a mapping, an unknown
            option, a bad ``goal`` or ``scene``.
        """
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
            raise InputError("seed", seed, "must be None or an integer >= 0")
        if options is not None and not isinstance(options, Mapping):
            raise InputError("options", options, "must be a mapping (scene, goal) or None")
        options = dict(options or {})
        unknown = set(options) - {"scene", "goal"}
        if unknown:
            raise InputError("options", sorted(unknown, key=str)[0], "unknown reset option")
        goal = check_goal(options["goal"], "options.goal") if "goal" in options else self.goal
        scene = options.get("scene", self.fixed_scene)
        _check_scene(scene, "options.scene")
        return goal, scene

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        rotate_deg, drive_m = action_motion(
            int(action),
            actions=self.actions,
            recovery_deg=self.recovery_deg,
            drive_m=self.drive_m,
            backoff_m=self.backoff_m,
        )
        outcome = self.sim.execute(rotate_deg, drive_m)
        self.steps += 1
        self.path.append(np.asarray(outcome.trajectory, dtype=float).reshape(-1, 3))
        start, end = outcome.start_pose, outcome.end_pose
        recovery = int(action) >= RECOVERY_ACTION and self.actions == "headings"
        if not outcome.success:
            self.counts["recovery_failures" if recovery else "move_failures"] += 1
        if drive_m > 0:
            self.counts["travelled_m"] += float(outcome.distance_m)
        goal = self.episode_goal
        if goal is None:
            # A turn in place (or the back-off) is no progress, though skid steering shifts
            # the body centre (~13 cm for the 140 deg recovery): rewarding that would pay a
            # policy for spinning.
            progress = math.hypot(end.x - start.x, end.y - start.y) if drive_m > 0 else 0.0
        else:
            progress = math.dist((start.x, start.y), goal) - math.dist((end.x, end.y), goal)
        reward = progress - (0.0 if outcome.success else self.failure_penalty)
        goal_info = self._goal_info(end, outcome.trajectory)
        if goal_info.get("goal_reached"):
            reward += self.goal_reward
        terminated = bool(outcome.terminal) or bool(goal_info.get("goal_reached"))
        truncated = not terminated and self.steps >= self.max_steps
        info = {
            "pose": _pose_list(end),
            "success": bool(outcome.success),
            "reason": outcome.reason,
            "distance_m": float(outcome.distance_m),
            "pushed": list(outcome.pushed),
            "rotate_deg": float(rotate_deg),
            "drive_m": float(drive_m),
            "outcome": outcome,
            **self._counts_info(),
            **goal_info,
        }
        if self.oracle and not terminated:
            info["truly_afforded"] = self.sim.try_behaviours()
        return self.sim.scan(), float(reward), terminated, truncated, info

    def _counts_info(self) -> dict[str, Any]:
        counts = dict(self.counts)
        travelled = counts["travelled_m"]
        for name in ("move_failures", "recovery_failures"):
            counts[f"{name}_per_100m"] = 100.0 * counts[name] / travelled if travelled > 0 else None
        return counts

    def _goal_info(self, pose: Any, trajectory: np.ndarray | None = None) -> dict[str, Any]:
        """The goal's distance and bearing from ``pose``; reached when the body centre came
        within the radius anywhere along ``trajectory`` (a 0.70 m drive may pass the goal)."""
        if self.episode_goal is None:
            return {}
        gx, gy = self.episode_goal
        distance = math.hypot(gx - pose.x, gy - pose.y)
        nearest = distance
        if trajectory is not None and len(trajectory):
            ticks = np.asarray(trajectory, dtype=float).reshape(-1, 3)
            nearest = min(nearest, float(np.hypot(ticks[:, 0] - gx, ticks[:, 1] - gy).min()))
        bearing = math.degrees(math.atan2(gy - pose.y, gx - pose.x)) - pose.yaw_deg
        return {
            "goal": [gx, gy],
            "goal_distance_m": distance,
            "goal_bearing_deg": (bearing + 180.0) % 360.0 - 180.0,
            "goal_reached": nearest <= self.goal_radius_m,
        }

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array" or self.scene is None:
            return None
        from afford.envs.plot import figure_rgb, path_figure

        return figure_rgb(path_figure(self.scene, self.path, robot=self.robot))

    def close(self) -> None:
        self.sim = None


def _is_real(value: Any) -> bool:
    """A finite real number (not a bool, not a string: those would pass or fail by accident)."""
    return (
        isinstance(value, int | float | np.integer | np.floating)
        and not isinstance(value, bool)
        and math.isfinite(value)
    )


def check_goal(goal: Any, field: str) -> tuple[float, float] | None:
    """``goal`` as (x, y) metres, or None; an :class:`InputError` naming ``field`` otherwise."""
    if goal is None:
        return None
    try:
        values = [float(v) for v in goal] if not isinstance(goal, str) else None
    except (TypeError, ValueError):
        values = None
    if (
        values is None
        or len(values) != 2
        or not all(_is_real(v) for v in goal)
        or not all(math.isfinite(v) for v in values)
    ):
        raise InputError(field, goal, "must be two finite numbers x, y (m)")
    return values[0], values[1]


def _check_scene(scene: Any, field: str) -> None:
    """Refuse anything but a Scene: the world builder reads a scene's fields with defaults, so a
    file name or a dict would silently become an empty world."""
    from afford.sim.scene import Scene

    if scene is not None and not isinstance(scene, Scene):
        raise InputError(
            field, scene, "must be a Scene (afford.io.scenes.load_scene reads one from a file)"
        )


def _check_room_params(room_params: Mapping[str, Any]) -> None:
    """Check the office sampler's parameters now, not at the first reset, naming this field."""
    from afford.sim.samplers.registry import resolve_params

    if not isinstance(room_params, Mapping):
        raise InputError("room_params", room_params, "must be a mapping of office parameters")
    try:
        resolve_params("office", room_params)
    except InputError as error:
        field = error.field
        suffix = field[len("params") :] if field.startswith("params") else f".{field}"
        raise InputError(f"room_params{suffix}", error.value, error.reason) from None


def _pose_list(pose: Any) -> list[float]:
    return [
        float(pose.x),
        float(pose.y),
        float(pose.z),
        float(pose.roll_deg),
        float(pose.pitch_deg),
        float(pose.yaw_deg),
    ]
