"""Navigation runs: a controller of :mod:`afford.control` driving the robot in a
:class:`~afford.envs.traverse.TraverseEnv`, step by step, with everything recorded.

One step (paper 5.5): scan from the current pose (the observation), predict the seven
affordances from it with the learned model (``predict_image``), let the controller decide
(a behaviour, a heading between two, or the recovery turn), execute it under physics, repeat.
:class:`ControllerPolicy` is that decision as a policy on the environment's ``"headings"``
action space, so the same controllers run on the environment as anyone's own policy would.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from afford.envs.traverse import TraverseEnv, motion_action

__all__ = [
    "MAX_MIN_MARGIN",
    "ControllerPolicy",
    "NavigationRun",
    "SituationPicker",
    "StepRecord",
    "check_min_margin",
    "run_navigation",
]


@dataclasses.dataclass(frozen=True)
class StepRecord:
    """What happened in one step of a navigation run.

    Attributes
    ----------
    step : int
        0-based.
    start_pose, end_pose : tuple of 6 float
        x, y, z (m), roll, pitch, yaw (deg) before and after.
    kind : str
        ``"behaviour"``, ``"heading"`` or ``"recovery"`` (nothing usable was afforded: a turn
        in place or the back-off).
    behaviour : int or None
        The behaviour's index when the decision was one of the seven.
    rotate_deg, drive_m : float
        The motion executed.
    afforded : tuple of 7 bool, or None
        The model's predictions on this step's scan (None for controllers without a model).
    margins : tuple of 7 float, or None
        Their SVM margins.
    considered : tuple of 7 bool
        What the controller took as afforded (predictions, the avoider's free corridors, the
        physics' truth for the oracle; all True for the random controller).
    truly_afforded : tuple of 7 bool, or None
        Each behaviour tried in physics from this step's start (the oracle only).
    success : bool
        Whether the motion succeeded in physics.
    reason : str
        Why it ended as it did (:data:`afford.sim.execution.REASONS`).
    distance_m : float
        Path length of the body centre in the floor plane.
    pushed : tuple of str
        Free objects moved more than 5 cm during the step.
    trajectory : ndarray, shape (T, 3)
        Body x, y (m) and yaw (deg) at each control tick.
    goal_distance_m : float or None
        The goal's distance at the step's end (m); None without a goal.
    """

    step: int
    start_pose: tuple[float, ...]
    end_pose: tuple[float, ...]
    kind: str
    behaviour: int | None
    rotate_deg: float
    drive_m: float
    afforded: tuple[bool, ...] | None
    margins: tuple[float, ...] | None
    considered: tuple[bool, ...]
    truly_afforded: tuple[bool, ...] | None
    success: bool
    reason: str
    distance_m: float
    pushed: tuple[str, ...]
    trajectory: np.ndarray
    goal_distance_m: float | None = None

    @property
    def acted_on_prediction(self) -> bool:
        """Whether the robot moved because its perception said the way was free."""
        return self.kind != "recovery" and self.afforded is not None

    def as_dict(self) -> dict[str, Any]:
        """Plain data for a JSON line (the trajectory left out)."""
        out = dataclasses.asdict(self)
        out.pop("trajectory")
        return out


@dataclasses.dataclass(frozen=True)
class NavigationRun:
    """A whole run: the room, the controller, the steps and how it ended.

    Attributes
    ----------
    scene : afford.sim.scene.Scene
        The room as it was at the start.
    controller : str
    seed : int
    steps : tuple of StepRecord
    terminated : bool
        The robot tipped over or fell.
    initial_objects, final_objects : dict of str to (3,) ndarray
        Positions of the free (pushable) objects at the start and at the end.
    images : dict of int to (360, 360) float32 ndarray
        The scans of the steps that ``keep_image`` kept (the situations to show).
    goal : (x, y) or None
        The run's goal (m, room frame).
    goal_reached : bool
        Whether the robot came within the environment's ``goal_radius_m`` of it (the run then
        ended).
    """

    scene: Any
    controller: str
    seed: int
    steps: tuple[StepRecord, ...]
    terminated: bool
    initial_objects: dict[str, np.ndarray]
    final_objects: dict[str, np.ndarray]
    images: dict[int, np.ndarray] = dataclasses.field(default_factory=dict)
    goal: tuple[float, float] | None = None
    goal_reached: bool = False


class SituationPicker:
    """Which steps' scans to keep for the range-image figure (Figure 13): the first failures,
    pushes and steps with nothing afforded, and a few headings between two behaviours (the
    cautious controller heads between two on most steps), ``max_total`` in all.

    Use as ``run_navigation(..., keep_image=SituationPicker())``.
    """

    def __init__(self, max_total: int = 6, max_headings: int = 2) -> None:
        self.max_total, self.max_headings = int(max_total), int(max_headings)
        self.kept: list[int] = []
        self.headings = 0

    def __call__(self, record: StepRecord) -> bool:
        if len(self.kept) >= self.max_total:
            return False
        eventful = (not record.success) or bool(record.pushed) or record.kind == "recovery"
        if not eventful:
            if record.kind != "heading" or self.headings >= self.max_headings:
                return False
            self.headings += 1
        self.kept.append(record.step)
        return True


#: The largest ``min_margin`` either way: past it nearly nothing (or everything) is afforded
#: for any model kind (SVM margins are about +-1 at the support vectors, the boosted trees'
#: log-odds rarely pass +-10).
MAX_MIN_MARGIN = 20.0


def check_min_margin(value: Any, field: str = "min_margin") -> float:
    """``value`` as a float margin threshold, or an :class:`~afford.errors.InputError` naming
    ``field``."""
    from afford.errors import InputError

    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, value, "must be a number")
    number = float(value)
    if not np.isfinite(number) or abs(number) > MAX_MIN_MARGIN:
        raise InputError(
            field, value, f"must be finite, in [-{MAX_MIN_MARGIN:g}, {MAX_MIN_MARGIN:g}]"
        )
    return number


class ControllerPolicy:
    """A controller of :mod:`afford.control` as a policy on a ``"headings"`` environment.

    Parameters
    ----------
    controller : afford.control.policies.Controller
    model : AffordanceModel, optional
        Predicts the affordances from each observation; needed by controllers that read
        predictions.
    memory : FailureMemory, optional
        What the robot felt: the behaviours and escapes that would repeat a motion that failed
        from about here are passed to the controller (``failed_here``, ``escape_failures``;
        default: a :class:`afford.control.memory.FailureMemory` with its defaults).
    learner : afford.learning.online.OnlineLearner, optional
        Learn while driving: after each executed behaviour (one of the seven exactly), its
        physics outcome labels the scan it was chosen on, and the learner updates that
        behaviour's model; the controller perceives with the updated model (``learner.model``,
        which replaces ``model``).
    remember : bool
        Keep the memory (default) and what the recent scans saw near the robot
        (:class:`afford.control.surroundings.Surroundings`, for the recovery's escapes).
        ``False``: the paper's architectures as drawn, acting on perception alone at every
        step.
    min_margin : float
        A behaviour is afforded when its margin is above this (default 0: the model's own
        prediction, the paper's). Above 0 the controller acts only on the predictions the
        model is surer of (the margin is the SVM's distance to its plane, the boosted trees'
        log-odds); measured in rooms in docs/navigation.md. Finite, in
        [-``MAX_MIN_MARGIN``, ``MAX_MIN_MARGIN``].
    """

    def __init__(
        self,
        controller: Any,
        model: Any = None,
        *,
        memory: Any = None,
        remember: bool = True,
        learner: Any = None,
        scanner: Any = None,
        min_margin: float = 0.0,
    ) -> None:
        from afford.control.memory import FailureMemory
        from afford.control.surroundings import Surroundings
        from afford.errors import InputError

        if learner is not None:
            model = learner.model
        if "prediction" in controller.needs and model is None:
            raise InputError("model", None, f"the {controller.name} controller needs a model")
        self.min_margin = check_min_margin(min_margin)
        self.controller = controller
        self.model = model
        self.learner = learner
        self._last_scan: np.ndarray | None = None
        self.memory = (memory or FailureMemory()) if remember else None
        if scanner is None and hasattr(model, "perception_configs"):
            scanner = model.perception_configs()[1]
        # The surroundings read the scans in the sensor's geometry (the model's by default).
        surroundings = Surroundings() if scanner is None else Surroundings(scanner=scanner)
        self.surroundings = surroundings if remember else None
        #: The last decision and what it saw (for the records).
        self.last: dict[str, Any] = {}
        self._decided_at: tuple[float, float, float] | None = None

    def reset(self, seed: int | None = None) -> None:
        """Start a run: reset the controller (the random one draws from ``seed``) and forget
        what was felt."""
        self.controller.reset(seed)
        if self.memory is not None:
            self.memory.reset()
        if self.surroundings is not None:
            self.surroundings.reset()
        self._decided_at = None
        self._last_scan = None

    def _learn_from_last(self, succeeded: bool) -> None:
        """The learner's example from the decision made last time, if it was one of the
        seven."""
        decision = self.last.get("decision")
        if self.learner is None or self._last_scan is None or decision is None:
            return
        if decision.kind != "behaviour":
            return  # a heading between two, or a recovery: no behaviour's label
        from afford.perception import extract_features

        config, scanner = self.learner.model.perception_configs()
        features = extract_features(self._last_scan, feature_config=config, scanner=scanner)
        self.learner.learn(features, decision.behaviour, succeeded)

    def __call__(
        self,
        observation: np.ndarray,
        info: dict[str, Any],
        *,
        recovery_deg: float,
        backoff_m: float | None = None,
    ) -> int:
        """The action for ``observation`` (a range image) and the step's ``info``."""
        from afford.control.policies import Observation

        failed_here = escape_failures = escape_blocked = None
        pose = info.get("pose")
        # The step's info says how the motion decided last time ended (none after a reset).
        after_failed_drive = (
            "success" in info and not info["success"] and float(info["drive_m"]) > 0
        )
        if "success" in info:
            self._learn_from_last(bool(info["success"]))
        if pose is not None:
            x, y, yaw = float(pose[0]), float(pose[1]), float(pose[5])
        if self.memory is not None and pose is not None:
            if self._decided_at is not None and "success" in info:
                # The outcome of the motion decided last time, felt where it stopped.
                self.memory.record(
                    start_yaw_deg=self._decided_at[2],
                    end_pose=pose,
                    rotate_deg=float(info["rotate_deg"]),
                    drive_m=float(info["drive_m"]),
                    success=bool(info["success"]),
                    reason=str(info.get("reason", "")),
                )
            failed_here = self.memory.failed_here(x, y, yaw)
            escape_failures = self.memory.failures_of(x, y, yaw, self.controller.escapes)
            self._decided_at = (x, y, yaw)
        if self.surroundings is not None and pose is not None:
            self.surroundings.add(observation, x, y, yaw)
            escape_blocked = self.surroundings.blocked(x, y, yaw, self.controller.escapes)
        afforded = margins = None
        if "prediction" in self.controller.needs:
            afforded, margins = self.model.predict_image(observation, return_margins=True)
            if self.min_margin != 0.0:
                afforded = np.asarray(margins) > self.min_margin
        truly = info.get("truly_afforded")
        decision = self.controller.decide(
            Observation(
                range_image=observation,
                afforded=afforded,
                margins=margins,
                truly_afforded=None if truly is None else np.asarray(truly, dtype=bool),
                failed_here=failed_here,
                escape_failures=escape_failures,
                escape_blocked=escape_blocked,
                after_failed_drive=after_failed_drive,
                goal_bearing_deg=info.get("goal_bearing_deg"),
                goal_distance_m=info.get("goal_distance_m"),
            )
        )
        self._last_scan = observation
        self.last = {
            "decision": decision,
            "afforded": afforded,
            "margins": margins,
            "truly": truly,
            "failed_here": failed_here,
            "escape_blocked": escape_blocked,
        }
        backoff = self.controller.backoff_m if backoff_m is None else backoff_m
        return motion_action(
            decision.rotate_deg, decision.drive_m, recovery_deg=recovery_deg, backoff_m=backoff
        )


def _bools(values: Any) -> tuple[bool, ...] | None:
    return None if values is None else tuple(bool(v) for v in np.asarray(values).ravel())


def run_navigation(
    env: TraverseEnv,
    policy: ControllerPolicy,
    *,
    seed: int,
    steps: int | None = None,
    scene: Any = None,
    goal: Any = None,
    on_step: Callable[[StepRecord], None] | None = None,
    keep_image: Callable[[StepRecord], bool] | None = None,
) -> NavigationRun:
    """Drive the robot with ``policy`` for up to ``steps`` steps (default ``env.max_steps``).

    Parameters
    ----------
    env : TraverseEnv
        With ``actions="headings"`` (and ``oracle=True`` for the oracle controller).
    policy : ControllerPolicy
    seed : int
        The reset's seed: the room (unless ``scene``), the scanner's noise and the random
        controller's draws.
    scene : Scene, optional
        The room to drive in (default: the environment's).
    goal : (x, y), optional
        A goal (m, room frame; default: the environment's): the run ends when it is reached.
    on_step : callable, optional
        Called with each :class:`StepRecord` as it is made (progress bars, streaming output).
    keep_image : callable, optional
        ``keep_image(record)``: keep the scan the step decided on in ``NavigationRun.images``
        (a whole run's scans would take 100 MB).
    """
    if env.actions != "headings":
        raise ValueError("run_navigation needs an environment with actions='headings'")
    if policy.controller.recovery_deg != env.recovery_deg:
        raise ValueError(
            f"the controller recovers by {policy.controller.recovery_deg} deg, the environment's "
            f"recovery action by {env.recovery_deg} deg"
        )
    if policy.controller.backoff_m != env.backoff_m:
        raise ValueError(
            f"the controller backs off {policy.controller.backoff_m} m, the environment's "
            f"back-off action {env.backoff_m} m"
        )
    if "physics" in policy.controller.needs and not env.oracle:
        raise ValueError(f"the {policy.controller.name} controller needs oracle=True")
    limit = env.max_steps if steps is None else min(int(steps), env.max_steps)
    options: dict[str, Any] = {} if scene is None else {"scene": scene}
    if goal is not None:
        options["goal"] = goal
    observation, info = env.reset(seed=seed, options=options)
    policy.reset(seed)
    initial = env.sim.object_positions()
    records: list[StepRecord] = []
    images: dict[int, np.ndarray] = {}
    terminated = fell = False
    for k in range(limit):
        start_pose = tuple(info["pose"])
        scan = observation
        action = policy(observation, info, recovery_deg=env.recovery_deg, backoff_m=env.backoff_m)
        seen = policy.last
        observation, _, terminated, truncated, info = env.step(action)
        fell = bool(info["outcome"].terminal)
        decision = seen["decision"]
        record = StepRecord(
            step=k,
            start_pose=start_pose,
            end_pose=tuple(info["pose"]),
            kind=decision.kind,
            behaviour=decision.behaviour,
            rotate_deg=float(info["rotate_deg"]),
            drive_m=float(info["drive_m"]),
            afforded=_bools(seen["afforded"]),
            margins=None
            if seen["margins"] is None
            else tuple(float(m) for m in np.asarray(seen["margins"]).ravel()),
            considered=_bools(decision.considered),
            truly_afforded=_bools(seen["truly"]),
            success=bool(info["success"]),
            reason=str(info["reason"]),
            distance_m=float(info["distance_m"]),
            pushed=tuple(info["pushed"]),
            trajectory=np.asarray(info["outcome"].trajectory, dtype=float).reshape(-1, 3),
            goal_distance_m=info.get("goal_distance_m"),
        )
        records.append(record)
        if keep_image is not None and keep_image(record):
            images[k] = scan
        if on_step is not None:
            on_step(record)
        if terminated or truncated:
            break
    return NavigationRun(
        scene=env.scene,
        controller=policy.controller.name,
        seed=int(seed),
        steps=tuple(records),
        # The environment also terminates at the goal; the run's flag is the physics' alone.
        terminated=fell,
        initial_objects=initial,
        final_objects=env.sim.object_positions(),
        images=images,
        goal=env.episode_goal,
        goal_reached=bool(info.get("goal_reached", False)),
    )
