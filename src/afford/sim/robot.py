"""The KURT3D-like six-wheeled skid-steer robot: its spec, and its MuJoCo model as an ``MjSpec``.

Robot frame (REP-103): the body centre on the floor at the origin, x forward, y left, z up.

The robot is composed into a world spec by :func:`add_robot` (and stands alone in
:func:`robot_model_spec`). Another body is another such function: one that adds a ``robot``
body with a free joint ``robot_root``, a ``scanner`` body, the sites ``body_centre`` and
``scan_origin``, and the wheel joints and velocity actuators of :data:`WHEEL_NAMES` (what
:class:`afford.sim.world.World` reads), its geoms in geom group 1.
"""

from __future__ import annotations

import mujoco

from afford.errors import InputError
from afford.validation import Float, PositiveFloat, frozen

__all__ = ["WHEEL_NAMES", "RobotSpec", "add_robot", "robot_model_spec"]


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


def _as_written(*values: float) -> list[float]:
    """``values`` to 6 significant digits: the precision 0.2.0 wrote the robot's MJCF with, so
    that its compiled model, and every episode recorded with it, stays bit-identical."""
    return [float(f"{v:.6g}") for v in values]


def add_robot(spec: mujoco.MjSpec, robot: RobotSpec) -> mujoco.MjsBody:
    """Compose the robot into the world ``spec``, standing at the origin, facing +x.

    Adds a ``robot`` body with a free joint (``robot_root``), the chassis box, the site
    ``body_centre`` at the chassis centre, a ``scanner`` body (the housing; the scanner's rays
    exclude it) with the site ``scan_origin``, and six wheel bodies with hinge joints; velocity
    actuators (torque-limited) and joint-position sensors on the wheels, all named as in
    :data:`WHEEL_NAMES`.

    The robot's geoms are in geom group 1 (the world's in group 0), so that the scanner can
    cast rays at the world alone: it precomputes where its rays meet the robot's own rigid body.
    The default classes ``wheel`` and ``chassis`` (children of ``spec``'s main class) carry
    friction, contact priority and colour.

    Returns
    -------
    mujoco.MjsBody
        The robot's root body in ``spec``.
    """
    wheel = spec.add_default("wheel", spec.default)
    wheel.geom.group = 1
    wheel.geom.condim = 3
    wheel.geom.friction = [*_as_written(robot.wheel_friction), 0.005, 0.0001]
    wheel.geom.priority = 1
    wheel.geom.rgba = [0.1, 0.1, 0.1, 1.0]
    chassis = spec.add_default("chassis", spec.default)
    chassis.geom.group = 1
    chassis.geom.condim = 3
    chassis.geom.friction = [*_as_written(robot.chassis_friction), 0.005, 0.0001]
    chassis.geom.priority = 2
    chassis.geom.rgba = [0.85, 0.45, 0.1, 1.0]

    # The body frame sits on the floor under the body centre at start; the chassis geom is
    # lifted by the clearance. Wheels rest on the floor.
    chassis_z = robot.ground_clearance_m + robot.body_height_m / 2
    hx, hy, hz = (s / 2 for s in robot.scanner_housing_size_m)
    housing_bottom = robot.ground_clearance_m + robot.body_height_m
    body = spec.worldbody.add_body(name="robot", pos=[0.0, 0.0, 0.0])
    body.add_freejoint(name="robot_root")
    body.add_geom(
        default=chassis,
        name="chassis",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=_as_written(robot.body_length_m / 2, robot.body_width_m / 2, robot.body_height_m / 2),
        pos=_as_written(0.0, 0.0, chassis_z),
        mass=_as_written(robot.chassis_mass_kg)[0],
    )
    body.add_site(name="body_centre", pos=_as_written(0.0, 0.0, chassis_z))
    scanner = body.add_body(
        name="scanner", pos=_as_written(robot.scanner_forward_m, 0.0, housing_bottom + hz)
    )
    scanner.add_geom(
        default=chassis,
        name="scanner_housing",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=_as_written(hx, hy, hz),
        mass=_as_written(robot.scanner_mass_kg)[0],
    )
    # The scan origin, relative to the housing centre.
    scanner.add_site(
        name="scan_origin", pos=_as_written(0.0, 0.0, robot.scanner_height_m - housing_bottom - hz)
    )
    for name, x, y in _wheel_places(robot):
        wheel_body = body.add_body(name=name, pos=_as_written(x, y, robot.wheel_radius_m))
        wheel_body.add_joint(
            name=name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 1.0, 0.0],
            armature=0.02,
            damping=0.01,
        )
        wheel_body.add_geom(
            default=wheel,
            name=name,
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[*_as_written(robot.wheel_radius_m, robot.wheel_width_m / 2), 0.0],
            euler=[90.0, 0.0, 0.0],
            mass=_as_written(robot.wheel_mass_kg)[0],
        )
    limit = _as_written(robot.wheel_torque_limit_n_m)[0]
    for name in WHEEL_NAMES:
        actuator = spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            forcerange=[-limit, limit],
        )
        actuator.set_to_velocity(kv=_as_written(robot.wheel_velocity_gain)[0])
    for name in WHEEL_NAMES:
        spec.add_sensor(
            name=name,
            type=mujoco.mjtSensor.mjSENS_JOINTPOS,
            objtype=mujoco.mjtObj.mjOBJ_JOINT,
            objname=name,
        )
    return body


def _wheel_places(robot: RobotSpec) -> list[tuple[str, float, float]]:
    """(name, x, y) of each wheel centre in the body frame, in the order of WHEEL_NAMES."""
    places = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        for i, x in enumerate(robot.wheel_x_m):
            places.append((f"wheel_{side}{i}", x, sign * robot.track_m / 2))
    return places


def robot_model_spec(robot: RobotSpec) -> mujoco.MjSpec:
    """The robot alone (no floor), as a model spec of its own: see :func:`add_robot`."""
    spec = mujoco.MjSpec()
    spec.modelname = "afford_robot"
    add_robot(spec, robot)
    return spec
