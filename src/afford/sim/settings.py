"""The simulator's settings: physics, the scene's default masses and frictions, and the limits
and tolerances of the behaviours (plain data, saved with every dataset)."""

from __future__ import annotations

from afford.behaviours import DRIVE_DISTANCE_M
from afford.errors import InputError
from afford.validation import Bool, PositiveFloat, frozen

__all__ = ["SimConfig"]


@frozen
class SimConfig:
    """Physics and behaviour-control settings; every number must be finite and positive.

    Parameters
    ----------
    timestep_s : float
        Physics step (5 ms): the outcomes of sampled episodes were the same at 2, 5 and 10 ms
        when it was chosen; a change moves every trajectory of tests/sim/test_reference.py.
    control_period_s : float
        Control loop period (20 ms, 50 Hz); a whole number of timesteps.
    sleep : bool
        Let MuJoCo put resting bodies to sleep (about 2x faster with clutter).
    sleep_tolerance : float
        MuJoCo's velocity threshold below which a resting body may fall asleep. 0.01 (against
        MuJoCo's 0.001) lets balls and lying cylinders sleep after the settle; outcomes of
        sampled episodes were unchanged (docs/benchmarks.md).
    settle_s : float
        Simulated time the world settles before the scan and the start state are taken
        (0.6 s: long enough for most resting objects to fall asleep, which every behaviour
        then profits from).
    floor_friction, object_friction : float
        Sliding friction of the floor and of the objects.
    ramp_friction : float
        Sliding friction of ramp surfaces (with contact priority over the wheels): with the
        wheels' 199 N of push, friction decides the steepest slope the robot can climb.
    lying_cylinder_mass_kg : float
        Default mass of a lying cylinder: heavy enough that sliding it along its axis needs
        more than the robot's push (0.5 x 60 kg x g = 294 N > 199 N), while rolling it across
        its axis stays easy.
    sphere_mass_kg : float
        Default mass of a ball (light: it rolls away when pushed).
    drive_speed_m_s : float
        Forward wheel speed while driving.
    turn_speed_m_s : float
        Wheel rim speed while rotating in place.
    drive_distance_m : float
        Forward distance of every behaviour (0.70 m), measured by the wheel encoders.
    rotate_tolerance_deg : float
        The rotation phase ends when the measured yaw is within this of its target.
    rotate_budget_s, drive_budget_s : float
        Time budgets of the two phases; a phase that runs out fails the behaviour. The
        rotation's is that of a turn up to 60 deg (the seven behaviours'); a larger turn
        (navigation's recoveries) gets it in proportion to its angle
        (:func:`afford.sim.execution.rotation_budget_s`).
    stuck_window_s, stuck_distance_m, stuck_angle_deg : float
        Stop a phase early when the body moved less than ``stuck_distance_m`` and turned less
        than ``stuck_angle_deg`` over ``stuck_window_s`` while commanded to move: it cannot
        reach its target any more (the outcome is certain).
    final_settle_s : float
        Time simulated with the motors off after a completed drive, before the final pose is
        read (a behaviour that has already failed is read where it stopped).
    min_progress_fraction : float
        Success needs a forward displacement along the intended heading of at least this
        fraction of ``drive_distance_m``.
    max_lateral_m : float
        Success needs the sideways deviation from the intended line to be at most this.
    max_heading_error_deg : float
        Success needs the final heading within this of the intended one.
    max_tilt_deg : float
        Roll or pitch beyond this at any time counts as tipped over (failure).
    max_drop_m : float
        The chassis sinking more than this below its start height at any time counts as a
        fall (failure): into a gap, off a ledge.
    """

    timestep_s: PositiveFloat = 0.005
    control_period_s: PositiveFloat = 0.02
    sleep: Bool = True
    sleep_tolerance: PositiveFloat = 0.01
    settle_s: PositiveFloat = 0.6
    floor_friction: PositiveFloat = 0.5
    object_friction: PositiveFloat = 0.5
    ramp_friction: PositiveFloat = 0.5
    lying_cylinder_mass_kg: PositiveFloat = 60.0
    sphere_mass_kg: PositiveFloat = 1.0
    drive_speed_m_s: PositiveFloat = 0.5
    turn_speed_m_s: PositiveFloat = 0.35
    drive_distance_m: PositiveFloat = DRIVE_DISTANCE_M
    rotate_tolerance_deg: PositiveFloat = 1.5
    rotate_budget_s: PositiveFloat = 4.0
    drive_budget_s: PositiveFloat = 4.0
    stuck_window_s: PositiveFloat = 0.3
    stuck_distance_m: PositiveFloat = 0.005
    stuck_angle_deg: PositiveFloat = 0.5
    final_settle_s: PositiveFloat = 0.2
    min_progress_fraction: PositiveFloat = 0.85
    max_lateral_m: PositiveFloat = 0.15
    max_heading_error_deg: PositiveFloat = 12.0
    max_tilt_deg: PositiveFloat = 40.0
    max_drop_m: PositiveFloat = 0.05

    def __post_init__(self) -> None:
        steps = self.control_period_s / self.timestep_s
        if abs(steps - round(steps)) > 1e-9:
            raise InputError(
                "control_period_s", self.control_period_s, "must be a whole number of timesteps"
            )

    @property
    def steps_per_control(self) -> int:
        """Physics steps per control tick."""
        return int(round(self.control_period_s / self.timestep_s))
