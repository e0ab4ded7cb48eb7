"""The robot's MuJoCo body, composed into a world's ``MjSpec``.

The robot is composed into a world spec by :func:`add_robot` (and stands alone in
:func:`robot_model_spec`). Another body is another such function: one that adds a ``robot``
body with a free joint ``robot_root``, a ``scanner`` body, the sites ``body_centre`` and
``scan_origin``, and the wheel joints and velocity actuators of :data:`WHEEL_NAMES` (what
:class:`afford.sim.world.World` reads), its geoms in geom group 1.
"""

from __future__ import annotations

import mujoco

from afford.sim.robot import WHEEL_NAMES, RobotSpec

__all__ = ["add_robot", "robot_model_spec"]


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
