"""The KURT3D-like six-wheeled skid-steer robot as plain data: its dimensions and drive.

Robot frame (REP-103): the body centre on the floor at the origin, x forward, y left, z up.

No MuJoCo here, so that a dataset's recorded robot can be read where no simulator is installed;
its MuJoCo body is built by :mod:`afford.sim.robot_body`.
"""

from __future__ import annotations

from afford.errors import InputError
from afford.validation import Float, PositiveFloat, frozen

__all__ = ["WHEEL_NAMES", "RobotSpec"]


@frozen
class RobotSpec:
    """Body, wheels, motors and scanner mount of the robot (defaults: the KURT3D indoor model).

    Every field can be overridden, so experiments can change the body (paper 5.2: affordances
    are relative to the body). Lengths, masses and the motor values must be finite and
    positive; ``wheel_x_m`` finite.

    Parameters
    ----------
    body_length_m, body_width_m, body_height_m : float
        The chassis box (0.43 x 0.325 x 0.215 m).
    ground_clearance_m : float
        Height of the chassis bottom above the floor (0.04 m).
    wheel_x_m : tuple of float
        x of the three wheels of each side, from the body centre (+0.14, 0, -0.14 m).
    track_m : float
        Distance between the left and right wheel centres (0.28 m).
    wheel_radius_m, wheel_width_m : float
        Wheels (0.0603 m radius, 0.035 m wide).
    total_mass_kg : float
        Whole robot, scanner included (22 kg).
    wheel_mass_kg : float
        Each wheel (part of the total).
    scanner_mass_kg : float
        The scanner and its housing (part of the total).
    max_speed_m_s : float
        Top speed (0.9 m/s): wheel velocity commands are clipped to it.
    wheel_torque_limit_n_m : float
        Torque limit of each wheel motor. With six wheels, 2 N m gives ~199 N of push against
        ~216 N of traction at friction 1: the robot pushes a ball but cannot shove a heavy box.
    wheel_velocity_gain : float
        Gain ``kv`` of the wheel velocity actuators (N m per rad/s).
    wheel_friction : float
        Tangential friction of the wheel tyres.
    chassis_friction : float
        Friction of chassis and scanner housing; low and with contact priority so that pushing
        with the body does not press objects into the floor (with the tyres' friction on the
        body, a shoved box is pressed down and the robot jams on it instead of pushing).
    scanner_forward_m : float
        Scanner origin ahead of the body centre (0.14 m).
    scanner_height_m : float
        Scanner origin above the floor (0.40 m).
    scanner_housing_size_m : tuple of float
        Full extents of the scanner housing box (x, y, z); it sits on the chassis top and collides
        like the rest of the body. Its top is at about 0.48 m.
    """

    body_length_m: PositiveFloat = 0.43
    body_width_m: PositiveFloat = 0.325
    body_height_m: PositiveFloat = 0.215
    ground_clearance_m: PositiveFloat = 0.04
    wheel_x_m: tuple[Float, Float, Float] = (0.14, 0.0, -0.14)
    track_m: PositiveFloat = 0.28
    wheel_radius_m: PositiveFloat = 0.0603
    wheel_width_m: PositiveFloat = 0.035
    total_mass_kg: PositiveFloat = 22.0
    wheel_mass_kg: PositiveFloat = 0.4
    scanner_mass_kg: PositiveFloat = 4.5
    max_speed_m_s: PositiveFloat = 0.9
    wheel_torque_limit_n_m: PositiveFloat = 2.0
    wheel_velocity_gain: PositiveFloat = 20.0
    wheel_friction: PositiveFloat = 1.0
    chassis_friction: PositiveFloat = 0.3
    scanner_forward_m: PositiveFloat = 0.14
    scanner_height_m: PositiveFloat = 0.40
    scanner_housing_size_m: tuple[PositiveFloat, PositiveFloat, PositiveFloat] = (0.12, 0.16, 0.225)

    def __post_init__(self) -> None:
        if self.chassis_mass_kg <= 0:
            raise InputError(
                "total_mass_kg",
                self.total_mass_kg,
                "must exceed the wheels' and the scanner's mass",
            )
        if self.ground_clearance_m >= self.wheel_radius_m * 2:
            raise InputError(
                "ground_clearance_m",
                self.ground_clearance_m,
                "must be below the wheel diameter",
            )
        housing_bottom = self.ground_clearance_m + self.body_height_m
        if self.scanner_height_m <= housing_bottom:
            raise InputError(
                "scanner_height_m", self.scanner_height_m, "must be above the chassis top"
            )

    @property
    def chassis_mass_kg(self) -> float:
        """Mass of the chassis box alone."""
        return self.total_mass_kg - 6 * self.wheel_mass_kg - self.scanner_mass_kg

    @property
    def height_m(self) -> float:
        """Overall height: the top of the scanner housing above the floor."""
        return self.ground_clearance_m + self.body_height_m + self.scanner_housing_size_m[2]

    @property
    def footprint_m(self) -> tuple[float, float]:
        """Overall (length, width) seen from above, wheels included."""
        width = max(self.body_width_m, self.track_m + self.wheel_width_m)
        length = max(
            self.body_length_m, 2 * max(abs(x) for x in self.wheel_x_m) + 2 * self.wheel_radius_m
        )
        return (length, width)


#: Names of the six wheel joints (and their actuators and sensors), left side first, front to
#: back.
WHEEL_NAMES = tuple(f"wheel_{side}{i}" for side in ("left", "right") for i in range(3))
