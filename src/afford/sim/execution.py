"""The seven move behaviours (paper 4.2) run under physics, and their outcomes.

:func:`run_behaviour` runs one of the seven from the world's start state (exploration);
:func:`run_motion` is the general motion behind it (any rotation, any forward distance, 0 for a
turn in place), from the start state or from wherever the world stands (navigation,
:mod:`afford.sim.navigation`).

Behaviour ``i`` (0..6) first rotates the robot in place by ``(i - 3) * 20`` deg (positive =
left, counter-clockwise) and then drives 0.70 m forward, as measured by its wheel encoders.
The rotation loop is closed on the measured yaw (a gyro): skid steering turns at only about a
third of the ideal rate. The drive holds the new heading. The control law (wheel speeds from
the measured yaw and encoders, the stuck/tipped/fell decisions) is :mod:`afford.control.move`'s,
called at every control tick; this module measures, steps the physics and judges the outcome.

Its outcome is decided only by what the robot actually achieved: the achieved pose change of
the body is compared with the intended motion (and the encoder estimate is recorded beside it).
A behaviour fails when the robot did not get there within the tolerances of
:class:`~afford.sim.world.SimConfig` and its time budgets, or tipped over, or fell. No rule on
objects is involved. A phase stops early once its outcome is certain: when the body has not
moved for ``stuck_window_s`` while commanded to, or has tipped or fallen.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, N_BEHAVIOURS
from afford.control.attitude import quat_yaw_deg, tilt_from_up_z_deg, wrap_deg
from afford.control.move import MotionMonitor, drive_speeds, rotate_speeds, skid_odometry
from afford.errors import InputError
from afford.sim.settings import SimConfig
from afford.sim.world import World

__all__ = [
    "BUDGET_TURN_DEG",
    "EFFECT_NAMES",
    "MAX_REVERSE_M",
    "N_BEHAVIOURS",
    "REASONS",
    "BehaviourResult",
    "run_behaviour",
    "rotation_budget_s",
    "run_motion",
]

#: The effect of a behaviour, in the start frame of the robot (x forward, y left), in order.
EFFECT_NAMES = (
    "forward_m",  # displacement along the intended heading
    "lateral_m",  # displacement across it (positive = left)
    "rise_m",  # change of the chassis height (climbing a ramp, falling)
    "rotation_deg",  # achieved yaw change
    "final_x_m",  # final body position, start frame
    "final_y_m",
    "final_yaw_deg",  # final heading relative to the start heading
    "max_tilt_deg",  # largest roll/pitch tilt during the behaviour
    "max_drop_m",  # largest sinking of the chassis below its start height
    "encoder_distance_m",  # forward distance estimated from the wheel encoders
    "encoder_rotation_deg",  # yaw change estimated from the wheel encoders (ideal skid model)
    "duration_s",  # simulated time the behaviour took
)

#: The longest drive backwards a motion may ask for (m): navigation's back-off is a short step
#: away from what blocked the robot, not a way of travelling (the scanner sees nothing behind).
MAX_REVERSE_M = 0.5

#: The largest turn of the seven behaviours (deg): ``SimConfig.rotate_budget_s`` is the time
#: budget of a turn up to this; a larger one (navigation's recovery turns of 100 and 140 deg)
#: gets the budget in proportion to its angle. With one budget for all, a 140 deg turn had 1.25
#: times its time on a bare floor where a 60 deg one has about 3 times, and a turn slowed by a
#: corner scraping a wall ran out of time a few degrees short though it never stopped turning
#: (measured in office rooms: 137-138 of 140 deg). A turn that can turn no further still ends
#: early, by the stuck check.
BUDGET_TURN_DEG = 60.0

#: Why a behaviour ended as it did.
REASONS = (
    "success",
    "blocked_rotation",
    "blocked_drive",
    "short",
    "off_line",
    "heading",
    "tipped",
    "fell",
)


@dataclasses.dataclass(frozen=True)
class BehaviourResult:
    """Outcome and effect of one behaviour.

    Attributes
    ----------
    index : int
        Behaviour index 0..6, or -1 for another motion (:func:`run_motion`).
    success : bool
        Whether the robot achieved the intended motion.
    reason : str
        One of :data:`REASONS`.
    effect : ndarray, shape (len(EFFECT_NAMES),), float64
        See :data:`EFFECT_NAMES`.
    trajectory : ndarray, shape (T, 3)
        Body x, y (m) and yaw (deg) in the world frame at the start and at each control tick.
    rotate_deg : float
        The commanded rotation in place (deg); NaN when not recorded.
    drive_m : float
        The commanded forward distance (m); NaN when not recorded.
    """

    index: int
    success: bool
    reason: str
    effect: np.ndarray
    trajectory: np.ndarray
    rotate_deg: float = math.nan
    drive_m: float = math.nan

    def as_dict(self) -> dict:
        """Plain-data view (for JSON)."""
        out = {
            "behaviour": self.index,
            "rotate_deg": self.rotate_deg
            if math.isfinite(self.rotate_deg)
            else BEHAVIOUR_ANGLES_DEG[self.index],
            "success": bool(self.success),
            "reason": self.reason,
        }
        out.update({name: float(v) for name, v in zip(EFFECT_NAMES, self.effect, strict=False)})
        return out


class _Sensors:
    """The robot's measurements at each control tick, fed to the controller's monitor.

    It runs at every control tick, so it reads MuJoCo's arrays through views taken once and
    does its arithmetic on Python floats (numpy calls on 3-element arrays cost more than the
    arithmetic); the values are the same as those of :meth:`World.pose` and friends.
    """

    def __init__(self, world: World) -> None:
        data = world.data
        self._xquat = data.xquat[world.robot_body]
        self._xmat = data.xmat[world.robot_body]
        self._centre = data.site_xpos[world.centre_site]
        self._qpos = data.qpos
        self._wheels = [int(i) for i in world.wheel_qpos]
        self._radius = world.robot.wheel_radius_m
        self._track = world.robot.track_m
        sim = world.sim
        self.start = world.pose()
        self.monitor = MotionMonitor(
            self.start.x,
            self.start.y,
            self.start.z,
            self.start.yaw_deg,
            stuck_window=max(1, int(round(sim.stuck_window_s / sim.control_period_s))),
            stuck_distance_m=sim.stuck_distance_m,
            stuck_angle_deg=sim.stuck_angle_deg,
            max_tilt_deg=sim.max_tilt_deg,
            max_drop_m=sim.max_drop_m,
        )
        self.encoder_start = [float(self._qpos[i]) for i in self._wheels]

    def tick(self) -> None:
        """Measure (what World.pose's yaw and World.tilt_deg compute) and tell the monitor."""
        cx, cy, cz = self._centre.tolist()
        self.monitor.tick(
            cx,
            cy,
            cz,
            quat_yaw_deg(*self._xquat.tolist()),
            tilt_from_up_z_deg(float(self._xmat[8])),
        )

    def encoder_motion(self) -> tuple[float, float]:
        """Forward distance (m) and yaw change (deg) from the wheel encoders (ideal model)."""
        qpos, radius = self._qpos, self._radius
        travel = [
            (float(qpos[i]) - s) * radius
            for i, s in zip(self._wheels, self.encoder_start, strict=True)
        ]
        return skid_odometry(travel, self._track)


def rotation_budget_s(sim: SimConfig, rotate_deg: float) -> float:
    """The time a turn in place of ``rotate_deg`` may take (s): ``sim.rotate_budget_s`` up to
    :data:`BUDGET_TURN_DEG`, in proportion to the angle beyond."""
    return sim.rotate_budget_s * max(1.0, abs(float(rotate_deg)) / BUDGET_TURN_DEG)


def run_behaviour(world: World, index: int) -> BehaviourResult:
    """Run behaviour ``index`` from the world's start state and judge its outcome.

    The world is first restored to its start state, so every behaviour starts from the same
    state of robot and objects. The same as ``run_motion(world, BEHAVIOUR_ANGLES_DEG[index],
    index=index)``.
    """
    if not 0 <= index < N_BEHAVIOURS:
        raise ValueError(f"behaviour index must be in 0..{N_BEHAVIOURS - 1}, got {index}")
    return run_motion(world, BEHAVIOUR_ANGLES_DEG[index], index=index)


def run_motion(
    world: World,
    rotate_deg: float,
    *,
    drive_m: float | None = None,
    index: int = -1,
    from_start_state: bool = True,
) -> BehaviourResult:
    """Rotate in place by ``rotate_deg``, then drive ``drive_m`` forward, and judge the outcome.

    A behaviour is the motion with its angle (:func:`run_behaviour`); navigation runs other
    headings (a turn of 10 deg, between two behaviours) and recovery turns in place.

    Parameters
    ----------
    world : World
    rotate_deg : float
        Rotation in place (deg, positive = left), in [-180, 180]. It must fit in its time
        budget (:func:`rotation_budget_s`: ``sim.rotate_budget_s`` up to 60 deg, in proportion
        beyond), or it fails as ``"blocked_rotation"``.
    drive_m : float, optional
        Distance by the wheel encoders (m); ``sim.drive_distance_m`` (0.70 m) by default. 0 is
        a turn in place: it succeeds when the rotation was achieved (final heading within
        ``sim.max_heading_error_deg``) and the robot neither tipped nor fell; no progress or
        line is asked of it. Negative drives backwards (navigation's back-off, beyond the
        paper), down to ``-MAX_REVERSE_M``, judged as a forward drive is, along the reverse
        direction.
    index : int
        Recorded as :attr:`BehaviourResult.index` (-1: not one of the seven behaviours).
    from_start_state : bool
        Restore ``world.start_state`` first (exploration: every behaviour from the same state).
        False runs from the world's current state and leaves it in its end state (navigation);
        ``duration_s`` and the trajectory then count from the current state.

    Returns
    -------
    BehaviourResult
        Effects in the frame of the robot where the motion started.
    """
    rotate_deg = _finite("rotate_deg", rotate_deg)
    if abs(rotate_deg) > 180.0:
        raise InputError("rotate_deg", rotate_deg, "must be in [-180, 180] deg")
    sim = world.sim
    drive = sim.drive_distance_m if drive_m is None else _finite("drive_m", drive_m)
    if drive < -MAX_REVERSE_M:
        raise InputError("drive_m", drive_m, f"must be >= -{MAX_REVERSE_M} (a short back-off)")
    if from_start_state:
        world.restore_state(world.start_state)
    model, data = world.model, world.data
    start_time = data.time
    steps = sim.steps_per_control
    sensors = _Sensors(world)
    monitor = sensors.monitor
    target_rotation = rotate_deg
    reason = None

    def step() -> None:
        mujoco.mj_step(model, data, nstep=steps)
        sensors.tick()

    # Phase 1: rotate in place, closed on the measured yaw.
    ticks = int(round(rotation_budget_s(sim, target_rotation) / sim.control_period_s))
    phase_start = len(monitor.trajectory)
    rotated = abs(target_rotation) < sim.rotate_tolerance_deg
    for _ in range(ticks if not rotated else 0):
        error = target_rotation - monitor.yaw_change()
        if abs(error) < sim.rotate_tolerance_deg:
            rotated = True
            break
        world.set_wheel_speeds(*rotate_speeds(error, sim.turn_speed_m_s))
        step()
        reason = monitor.fallen()
        if reason or monitor.stuck(phase_start):
            break
    if not rotated and reason is None:
        reason = "blocked_rotation"

    # Phase 2: drive forward by the encoders, holding the heading (none for a turn in place).
    # Backwards (drive < 0) the same law runs on the mirrored distance: (left, right) become
    # (-right, -left), which keeps the heading correction turning the same way.
    backwards = drive < 0
    if reason is None and drive != 0:
        world.set_wheel_speeds(0.0, 0.0)
        ticks = int(round(sim.drive_budget_s / sim.control_period_s))
        phase_start = len(monitor.trajectory)
        encoder_start = sensors.encoder_motion()[0]
        length = abs(drive)
        driven = False
        for _ in range(ticks):
            distance = sensors.encoder_motion()[0] - encoder_start
            if backwards:
                distance = -distance
            if distance >= length:
                driven = True
                break
            heading_error = target_rotation - monitor.yaw_change()
            remaining = length - distance
            left, right = drive_speeds(remaining, heading_error, sim.drive_speed_m_s)
            world.set_wheel_speeds(*((-right, -left) if backwards else (left, right)))
            step()
            reason = monitor.fallen()
            if reason or monitor.stuck(phase_start):
                break
        if not driven and reason is None:
            reason = "blocked_drive"

    # Motors off; let the body come to rest before the final pose is read. A behaviour that
    # has already failed cannot succeed any more: its effect is read where it stopped.
    world.set_wheel_speeds(0.0, 0.0)
    if reason is None:
        for _ in range(int(round(sim.final_settle_s / sim.control_period_s))):
            step()
        reason = monitor.fallen()

    # The achieved motion, in the start frame.
    start, end = sensors.start, world.pose()
    heading0 = math.radians(start.yaw_deg)
    dx, dy = end.x - start.x, end.y - start.y
    local_x = math.cos(heading0) * dx + math.sin(heading0) * dy
    local_y = -math.sin(heading0) * dx + math.cos(heading0) * dy
    intended = math.radians(target_rotation)
    # The rotation is in place, so the intended end point lies on the line at that heading.
    forward = math.cos(intended) * local_x + math.sin(intended) * local_y
    lateral = -math.sin(intended) * local_x + math.cos(intended) * local_y
    rise = end.z - start.z
    # Progress is measured along the path actually driven: up a ramp it includes the climb.
    progress = math.copysign(math.hypot(forward, rise), -forward if backwards else forward)
    rotation = monitor.yaw_change()
    if reason is None:
        if drive != 0 and progress < sim.min_progress_fraction * abs(drive):
            reason = "short"
        elif drive != 0 and abs(lateral) > sim.max_lateral_m:
            reason = "off_line"
        elif abs(rotation - target_rotation) > sim.max_heading_error_deg:
            reason = "heading"
        else:
            reason = "success"
    encoder_distance, encoder_rotation = sensors.encoder_motion()
    effect = np.array(
        [
            forward,
            lateral,
            rise,
            rotation,
            local_x,
            local_y,
            wrap_deg(end.yaw_deg - start.yaw_deg),
            monitor.max_tilt_deg,
            monitor.max_drop_m,
            encoder_distance,
            encoder_rotation,
            data.time - start_time,
        ]
    )
    return BehaviourResult(
        index=index,
        success=reason == "success",
        reason=reason,
        effect=effect,
        trajectory=np.array(monitor.trajectory),
        rotate_deg=rotate_deg,
        drive_m=drive,
    )


def _finite(field: str, value: float) -> float:
    """``value`` as a finite float, or an InputError naming ``field``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "must be a number") from None
    if not math.isfinite(number):
        raise InputError(field, value, "must be finite")
    return number
