"""The KURT3D-like six-wheeled skid-steer robot: its spec and its MJCF.

Robot frame (REP-103): the body centre on the floor at the origin, x forward, y left, z up.
"""

from __future__ import annotations

import dataclasses
import math

from afford.errors import InputError


@dataclasses.dataclass(frozen=True, kw_only=True)
class RobotSpec:
    """Body, wheels, motors and scanner mount of the robot (defaults: the KURT3D indoor model).

    Every field can be overridden, so experiments can change the body (paper 5.2: affordances
    are relative to the body).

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
        with the body does not press objects into the floor (FACTS: the pitfall of a shoved box).
    scanner_forward_m : float
        Scanner origin ahead of the body centre (0.14 m).
    scanner_height_m : float
        Scanner origin above the floor (0.40 m).
    scanner_housing_size_m : tuple of float
        Full extents of the scanner housing box (x, y, z); it sits on the chassis top and collides
        like the rest of the body. Its top is at about 0.48 m.
    """

    body_length_m: float = 0.43
    body_width_m: float = 0.325
    body_height_m: float = 0.215
    ground_clearance_m: float = 0.04
    wheel_x_m: tuple[float, float, float] = (0.14, 0.0, -0.14)
    track_m: float = 0.28
    wheel_radius_m: float = 0.0603
    wheel_width_m: float = 0.035
    total_mass_kg: float = 22.0
    wheel_mass_kg: float = 0.4
    scanner_mass_kg: float = 4.5
    max_speed_m_s: float = 0.9
    wheel_torque_limit_n_m: float = 2.0
    wheel_velocity_gain: float = 20.0
    wheel_friction: float = 1.0
    chassis_friction: float = 0.3
    scanner_forward_m: float = 0.14
    scanner_height_m: float = 0.40
    scanner_housing_size_m: tuple[float, float, float] = (0.12, 0.16, 0.225)

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            values = value if isinstance(value, tuple) else (value,)
            for item in values:
                if not (isinstance(item, int | float) and math.isfinite(item)):
                    raise InputError(f"robot.{field.name}", value, "must be finite numbers")
            if field.name != "wheel_x_m" and any(item <= 0 for item in values):
                raise InputError(f"robot.{field.name}", value, "must be positive")
        chassis_mass = self.total_mass_kg - 6 * self.wheel_mass_kg - self.scanner_mass_kg
        if chassis_mass <= 0:
            raise InputError(
                "robot.total_mass_kg",
                self.total_mass_kg,
                "must exceed the wheels' and the scanner's mass",
            )
        if self.ground_clearance_m >= self.wheel_radius_m * 2:
            raise InputError(
                "robot.ground_clearance_m",
                self.ground_clearance_m,
                "must be below the wheel diameter",
            )
        housing_bottom = self.ground_clearance_m + self.body_height_m
        if self.scanner_height_m <= housing_bottom:
            raise InputError(
                "robot.scanner_height_m", self.scanner_height_m, "must be above the chassis top"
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


#: Names of the six wheel joints, left side first, front to back.
WHEEL_NAMES = tuple(f"wheel_{side}{i}" for side in ("left", "right") for i in range(3))


def robot_mjcf(spec: RobotSpec) -> str:
    """The robot's ``<body>`` (to sit in ``<worldbody>``) and its actuators/sensors.

    Returns
    -------
    str
        MJCF: a ``<body name="robot">`` with a free joint, the chassis, six wheel bodies with
        hinge joints, and a welded ``scanner`` body (excluded from ray casting) whose frame
        origin is the scan origin. Actuators and sensors are returned by
        :func:`robot_actuators_mjcf`.
    """
    half_length = spec.body_length_m / 2
    half_width = spec.body_width_m / 2
    half_height = spec.body_height_m / 2
    # The body frame sits on the floor under the body centre at start; the chassis geom is
    # lifted by the clearance. Wheels rest on the floor.
    chassis_z = spec.ground_clearance_m + half_height
    hx, hy, hz = (s / 2 for s in spec.scanner_housing_size_m)
    housing_bottom = spec.ground_clearance_m + spec.body_height_m
    scan_origin_local_z = spec.scanner_height_m - housing_bottom - hz  # housing-centre relative
    chassis_inertia_mass = spec.chassis_mass_kg
    wheels = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        for i, x in enumerate(spec.wheel_x_m):
            y = sign * spec.track_m / 2
            wheels.append(
                f'<body name="wheel_{side}{i}" pos="{x:.6g} {y:.6g} {spec.wheel_radius_m:.6g}">'
                f'<joint name="wheel_{side}{i}" type="hinge" axis="0 1 0" armature="0.02" '
                f'damping="0.01"/>'
                f'<geom name="wheel_{side}{i}" class="wheel" type="cylinder" '
                f'size="{spec.wheel_radius_m:.6g} {spec.wheel_width_m / 2:.6g}" '
                f'euler="90 0 0" mass="{spec.wheel_mass_kg:.6g}"/></body>'
            )
    return f"""
<body name="robot" pos="0 0 0">
  <freejoint name="robot_root"/>
  <geom name="chassis" class="chassis" type="box"
        size="{half_length:.6g} {half_width:.6g} {half_height:.6g}"
        pos="0 0 {chassis_z:.6g}" mass="{chassis_inertia_mass:.6g}"/>
  <site name="body_centre" pos="0 0 {chassis_z:.6g}"/>
  <body name="scanner" pos="{spec.scanner_forward_m:.6g} 0 {housing_bottom + hz:.6g}">
    <geom name="scanner_housing" class="chassis" type="box" size="{hx:.6g} {hy:.6g} {hz:.6g}"
          mass="{spec.scanner_mass_kg:.6g}"/>
    <site name="scan_origin" pos="0 0 {scan_origin_local_z:.6g}"/>
  </body>
  {"".join(wheels)}
</body>
"""


def robot_defaults_mjcf(spec: RobotSpec) -> str:
    """The ``<default>`` classes for wheels and chassis.

    The robot's geoms are in geom group 1 (the world's in group 0), so that the scanner can cast
    rays at the world alone: it precomputes where its rays meet the robot's own rigid body.
    """
    return f"""
<default class="wheel">
  <geom group="1" condim="3" friction="{spec.wheel_friction:.6g} 0.005 0.0001" priority="1"
        rgba="0.1 0.1 0.1 1"/>
</default>
<default class="chassis">
  <geom group="1" condim="3" friction="{spec.chassis_friction:.6g} 0.005 0.0001" priority="2"
        rgba="0.85 0.45 0.1 1"/>
</default>
"""


def robot_actuators_mjcf(spec: RobotSpec) -> str:
    """Velocity actuators on the six wheels (torque-limited) and the sensors."""
    limit = spec.wheel_torque_limit_n_m
    actuators = "".join(
        f'<velocity name="{name}" joint="{name}" kv="{spec.wheel_velocity_gain:.6g}" '
        f'forcelimited="true" forcerange="{-limit:.6g} {limit:.6g}"/>'
        for name in WHEEL_NAMES
    )
    sensors = "".join(f'<jointpos name="{name}" joint="{name}"/>' for name in WHEEL_NAMES)
    return f"<actuator>{actuators}</actuator><sensor>{sensors}</sensor>"
