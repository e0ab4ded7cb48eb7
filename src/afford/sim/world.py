"""A scene spec turned into a MuJoCo world with the robot in it, read through named accessors.

Heavy objects that the robot cannot move (boxes, upright cylinders, ramps, hanging boxes,
furniture) are static geoms unless given a ``mass_kg``: the robot's torque limit already keeps
it from shoving them, and static geoms cost the solver nothing. Spheres and lying cylinders are
free bodies. A scene with gaps gets a floor of boxes with the trenches cut out; otherwise the
floor is a plane.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import mujoco
import numpy as np

from afford.behaviours import DRIVE_DISTANCE_M
from afford.errors import InputError
from afford.sim.robot import (
    WHEEL_NAMES,
    RobotSpec,
    robot_actuators_mjcf,
    robot_defaults_mjcf,
    robot_mjcf,
)


@dataclasses.dataclass(frozen=True, kw_only=True)
class SimConfig:
    """Physics and behaviour-control settings.

    Parameters
    ----------
    timestep_s : float
        Physics step (5 ms: outcomes agreed at 2, 5 and 10 ms, FACTS).
    control_period_s : float
        Control loop period (20 ms, 50 Hz).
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
        Time budgets of the two phases; a phase that runs out fails the behaviour.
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

    timestep_s: float = 0.005
    control_period_s: float = 0.02
    sleep: bool = True
    sleep_tolerance: float = 0.01
    settle_s: float = 0.6
    floor_friction: float = 0.5
    object_friction: float = 0.5
    ramp_friction: float = 0.5
    lying_cylinder_mass_kg: float = 60.0
    sphere_mass_kg: float = 1.0
    drive_speed_m_s: float = 0.5
    turn_speed_m_s: float = 0.35
    drive_distance_m: float = DRIVE_DISTANCE_M
    rotate_tolerance_deg: float = 1.5
    rotate_budget_s: float = 4.0
    drive_budget_s: float = 4.0
    stuck_window_s: float = 0.3
    stuck_distance_m: float = 0.005
    stuck_angle_deg: float = 0.5
    final_settle_s: float = 0.2
    min_progress_fraction: float = 0.85
    max_lateral_m: float = 0.15
    max_heading_error_deg: float = 12.0
    max_tilt_deg: float = 40.0
    max_drop_m: float = 0.05

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool):
                continue
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InputError(f"sim.{field.name}", value, "must be a finite positive number")
        steps = self.control_period_s / self.timestep_s
        if abs(steps - round(steps)) > 1e-9:
            raise InputError(
                "sim.control_period_s", self.control_period_s, "must be a whole number of timesteps"
            )

    @property
    def steps_per_control(self) -> int:
        """Physics steps per control tick."""
        return int(round(self.control_period_s / self.timestep_s))


def _f(*values: float) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def _static_box(name: str, centre: Any, half: Any, yaw_deg: float, cls: str = "object") -> str:
    return (
        f'<geom name="{name}" class="{cls}" type="box" pos="{_f(*centre)}" '
        f'size="{_f(*half)}" euler="0 0 {yaw_deg:.9g}"/>'
    )


class _Builder:
    """Collects MJCF for one scene."""

    def __init__(self, config: SimConfig, frozen: dict[str, Any] | None = None) -> None:
        self.config = config
        # name -> (position, quaternion) of free bodies to freeze there as static geoms
        self.frozen = frozen
        self.assets: list[str] = []
        self.world: list[str] = []
        self.free_bodies: list[str] = []

    def add(self, index: int, obj: Any) -> None:
        kind = getattr(obj, "kind", None)
        name = f"obj{index}_{kind}"
        method = getattr(self, f"_add_{kind}", None)
        if method is None:
            raise InputError(f"objects[{index}].kind", kind, "is not a kind the world can build")
        method(name, obj)

    def _add_box(self, name: str, obj: Any) -> None:
        sx, sy, sz = obj.size
        centre = (obj.center[0], obj.center[1], sz / 2)
        if obj.mass_kg is None:
            self.world.append(_static_box(name, centre, (sx / 2, sy / 2, sz / 2), obj.yaw_deg))
        else:
            self._free(
                name,
                centre,
                f'type="box" size="{_f(sx / 2, sy / 2, sz / 2)}"',
                obj.mass_kg,
                euler=(0, 0, obj.yaw_deg),
            )

    def _add_sphere(self, name: str, obj: Any) -> None:
        mass = self.config.sphere_mass_kg if obj.mass_kg is None else obj.mass_kg
        centre = (obj.center[0], obj.center[1], obj.radius)
        self._free(name, centre, f'type="sphere" size="{obj.radius:.9g}"', mass)

    def _add_cylinder(self, name: str, obj: Any) -> None:
        half_length = obj.length / 2
        if not obj.lying:
            centre = (obj.center[0], obj.center[1], half_length)
            geom = (
                f'<geom name="{name}" class="object" type="cylinder" pos="{_f(*centre)}" '
                f'size="{_f(obj.radius, half_length)}"/>'
            )
            if obj.mass_kg is None:
                self.world.append(geom)
            else:
                self._free(
                    name,
                    centre,
                    f'type="cylinder" size="{_f(obj.radius, half_length)}"',
                    obj.mass_kg,
                )
            return
        mass = self.config.lying_cylinder_mass_kg if obj.mass_kg is None else obj.mass_kg
        centre = (obj.center[0], obj.center[1], obj.radius)
        # The cylinder's own axis is z: tip it onto the floor (about y), then yaw it.
        self._free(
            name,
            centre,
            f'type="cylinder" size="{_f(obj.radius, half_length)}"',
            mass,
            euler=(0, 90, obj.axis_yaw_deg),
            eulerseq="zyx",
        )

    def _add_ramp(self, name: str, obj: Any) -> None:
        half_l, half_w = obj.length / 2, obj.width / 2
        # A wedge thinner than 1 mm is floor to the robot; keep its hull non-degenerate.
        height = max(obj.length * math.tan(math.radians(obj.slope_deg)), 1e-3)
        vertices = [
            (-half_l, -half_w, 0),
            (-half_l, half_w, 0),
            (half_l, -half_w, 0),
            (half_l, half_w, 0),
            (half_l, -half_w, height),
            (half_l, half_w, height),
        ]
        self.assets.append(f'<mesh name="{name}" vertex="{_f(*np.ravel(vertices))}"/>')
        self.world.append(
            f'<geom name="{name}" class="ramp" type="mesh" mesh="{name}" '
            f'pos="{_f(obj.center[0], obj.center[1], 0)}" euler="0 0 {obj.yaw_deg:.9g}"/>'
        )

    def _add_hanging_box(self, name: str, obj: Any) -> None:
        sx, sy, sz = obj.size
        self.world.append(_static_box(name, obj.center, (sx / 2, sy / 2, sz / 2), obj.yaw_deg))

    def _add_parts(self, name: str, obj: Any) -> None:
        for part in obj.parts():
            half = tuple(s / 2 for s in part.size)
            self.world.append(_static_box(f"{name}_{part.name}", part.center, half, part.yaw_deg))

    _add_table = _add_parts
    _add_chair = _add_parts

    def _add_gap(self, name: str, obj: Any) -> None:
        # Gaps shape the floor; handled in `floor` once all gaps are known.
        pass

    def _free(
        self,
        name: str,
        centre: Any,
        geom_attrs: str,
        mass: float,
        *,
        euler: Any = (0, 0, 0),
        eulerseq: str | None = None,
    ) -> None:
        if self.frozen is not None:
            position, quat = self.frozen[name]
            # Full precision: the frozen copy must stand exactly where the body is.
            exact = [repr(float(v)) for v in (*position, *quat)]
            self.world.append(
                f'<geom name="{name}" class="object" {geom_attrs} '
                f'pos="{" ".join(exact[:3])}" quat="{" ".join(exact[3:])}"/>'
            )
            return
        # eulerseq is a compiler-wide option in MJCF, so each body gets an explicit quaternion.
        quat = _euler_quat(euler, eulerseq or "xyz")
        self.free_bodies.append(
            f'<body name="{name}" pos="{_f(*centre)}" quat="{_f(*quat)}">'
            f'<freejoint name="{name}"/>'
            f'<geom name="{name}" class="object" {geom_attrs} mass="{mass:.9g}"/></body>'
        )

    def floor(self, gaps: list[Any]) -> str:
        if not gaps:
            return '<geom name="floor" class="floor" type="plane" size="0 0 0.05"/>'
        yaw = gaps[0].yaw_deg
        normal = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw))])
        intervals = sorted(
            (
                float(np.dot(g.center, normal)) - g.width / 2,
                float(np.dot(g.center, normal)) + g.width / 2,
                g.depth,
            )
            for g in gaps
        )
        reach = 12.0  # beyond the scanner's 8 m in every direction
        deepest = max(depth for _, _, depth in intervals)
        edges = [-reach] + [e for lo, hi, _ in intervals for e in (lo, hi)] + [reach]
        parts = []
        thickness = deepest + 0.05
        for k in range(0, len(edges), 2):
            lo, hi = edges[k], edges[k + 1]
            mid = (lo + hi) / 2
            centre_xy = normal * mid
            parts.append(
                _static_box(
                    f"floor{k // 2}",
                    (*centre_xy, -thickness / 2),
                    ((hi - lo) / 2, reach, thickness / 2),
                    yaw,
                    cls="floor",
                )
            )
        for k, (lo, hi, depth) in enumerate(intervals):
            centre_xy = normal * ((lo + hi) / 2)
            parts.append(
                _static_box(
                    f"gap{k}_bottom",
                    (*centre_xy, -depth - 0.025),
                    ((hi - lo) / 2 + 0.01, reach, 0.025),
                    yaw,
                    cls="floor",
                )
            )
        return "".join(parts)


def _euler_quat(euler_deg: Any, seq: str) -> np.ndarray:
    """Quaternion of intrinsic rotations (MuJoCo's lower-case ``eulerseq``), in degrees."""
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    for axis_name, angle in zip(seq, euler_deg, strict=False):
        axis = np.zeros(3)
        axis["xyz".index(axis_name.lower())] = 1.0
        step = np.zeros(4)
        mujoco.mju_axisAngle2Quat(step, axis, math.radians(angle))
        out = np.zeros(4)
        mujoco.mju_mulQuat(out, quat, step)
        quat = out
    return quat


def frozen_scene_mjcf(scene: Any, sim: SimConfig, poses: dict[str, Any]) -> str:
    """MJCF of ``scene`` without the robot, every free object frozen at ``poses``.

    The same geoms as :func:`scene_mjcf` (same meshes, same floor), all static, in the world
    body: a model to cast rays in. ``poses`` maps each free body's name to its world position
    (3,) and quaternion (4,).
    """
    builder = _Builder(sim, frozen=poses)
    objects = list(getattr(scene, "objects", ()))
    for index, obj in enumerate(objects):
        builder.add(index, obj)
    gaps = [obj for obj in objects if getattr(obj, "kind", None) == "gap"]
    return f"""<mujoco model="afford_scene_frozen">
  <compiler angle="degree" autolimits="true"/>
  <default>
    <default class="floor"><geom rgba="0.6 0.6 0.6 1"/></default>
    <default class="object"><geom rgba="0.3 0.5 0.8 1"/></default>
    <default class="ramp"><geom rgba="0.7 0.6 0.4 1"/></default>
  </default>
  <asset>{"".join(builder.assets)}</asset>
  <worldbody>
    {builder.floor(gaps)}
    {"".join(builder.world)}
  </worldbody>
</mujoco>"""


def scene_mjcf(scene: Any, robot: RobotSpec, sim: SimConfig) -> str:
    """The whole MJCF document for ``scene`` with the robot at the origin facing +x."""
    builder = _Builder(sim)
    objects = list(getattr(scene, "objects", ()))
    for index, obj in enumerate(objects):
        builder.add(index, obj)
    gaps = [obj for obj in objects if getattr(obj, "kind", None) == "gap"]
    flags = '<flag sleep="enable"/>' if sim.sleep else ""
    return f"""<mujoco model="afford_scene">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="{sim.timestep_s:.9g}" integrator="implicitfast" cone="pyramidal"
          solver="Newton" iterations="50" ls_iterations="20"
          sleep_tolerance="{sim.sleep_tolerance:.9g}">{flags}</option>
  <size memory="20M"/>
  <default>
    <geom solref="0.02 1" solimp="0.9 0.95 0.001"/>
    <default class="floor"><geom condim="3" friction="{sim.floor_friction:.9g} 0.005 0.0001"
        rgba="0.6 0.6 0.6 1"/></default>
    <default class="object"><geom condim="3" friction="{sim.object_friction:.9g} 0.005 0.0001"
        rgba="0.3 0.5 0.8 1"/></default>
    <default class="ramp"><geom condim="3" friction="{sim.ramp_friction:.9g} 0.005 0.0001"
        priority="3" rgba="0.7 0.6 0.4 1"/></default>
    {robot_defaults_mjcf(robot)}
  </default>
  <asset>{"".join(builder.assets)}</asset>
  <worldbody>
    {builder.floor(gaps)}
    {"".join(builder.world)}
    {robot_mjcf(robot)}
    {"".join(builder.free_bodies)}
  </worldbody>
  {robot_actuators_mjcf(robot)}
</mujoco>"""


def quat_yaw_deg(w: float, x: float, y: float, z: float) -> float:
    """Yaw (deg) of the unit quaternion ``(w, x, y, z)`` (z-y-x Euler angles)."""
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def tilt_from_up_z_deg(up_z: float) -> float:
    """Angle (deg) between a body's up axis and the vertical, from the axis' world z."""
    return math.degrees(math.acos(max(-1.0, min(1.0, up_z))))


@dataclasses.dataclass(frozen=True)
class Pose:
    """Pose of the robot body in the world: position (m) and roll, pitch, yaw (deg)."""

    x: float
    y: float
    z: float
    roll_deg: float
    pitch_deg: float
    yaw_deg: float


class World:
    """A compiled scene with the robot: MuJoCo model, data and named accessors.

    Parameters
    ----------
    scene : Scene
        The scene spec (plain data).
    robot : RobotSpec
    sim : SimConfig
    """

    def __init__(
        self, scene: Any, *, robot: RobotSpec | None = None, sim: SimConfig | None = None
    ) -> None:
        self.scene = scene
        self.robot = robot or RobotSpec()
        self.sim = sim or SimConfig()
        self.xml = scene_mjcf(scene, self.robot, self.sim)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        model = self.model
        self.robot_body = model.body("robot").id
        self.scanner_body = model.body("scanner").id
        self.scan_site = model.site("scan_origin").id
        self.centre_site = model.site("body_centre").id
        root = model.joint("robot_root")
        self._root_qpos = int(root.qposadr[0])
        self._root_dof = int(root.dofadr[0])
        self.wheel_qpos = np.array([model.joint(n).qposadr[0] for n in WHEEL_NAMES])
        self.wheel_actuators = np.array([model.actuator(n).id for n in WHEEL_NAMES])
        self._left_actuators = [int(a) for a in self.wheel_actuators[:3]]
        self._right_actuators = [int(a) for a in self.wheel_actuators[3:]]
        mujoco.mj_forward(model, self.data)
        self.start_state = self.save_state()

    # -- state --------------------------------------------------------------------------------
    def save_state(self) -> mujoco.MjData:
        """A complete copy of the simulation state (including solver warm start and sleep
        state), so that restoring it makes what follows bit-identical."""
        snapshot = mujoco.MjData(self.model)
        mujoco.mj_copyData(snapshot, self.model, self.data)
        return snapshot

    def restore_state(self, state: mujoco.MjData) -> None:
        """Return robot and objects exactly to a saved state."""
        mujoco.mj_copyData(self.data, self.model, state)

    def settle(self) -> None:
        """Let the world come to rest with motors off; the result is the new start state."""
        self.set_wheel_speeds(0.0, 0.0)
        steps = int(round(self.sim.settle_s / self.sim.timestep_s))
        if steps:
            mujoco.mj_step(self.model, self.data, nstep=steps)
        self.data.time = 0.0
        mujoco.mj_forward(self.model, self.data)
        # Into the existing snapshot: a new MjData allocates the whole arena (~0.8 ms).
        mujoco.mj_copyData(self.start_state, self.model, self.data)

    # -- accessors ----------------------------------------------------------------------------
    def pose(self) -> Pose:
        """The robot body's pose (of its chassis centre) in the world frame."""
        quat = self.data.xquat[self.robot_body]
        w, x, y, z = quat.tolist()
        roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
        centre = self.data.site_xpos[self.centre_site]
        return Pose(
            float(centre[0]),
            float(centre[1]),
            float(centre[2]),
            math.degrees(roll),
            math.degrees(pitch),
            quat_yaw_deg(w, x, y, z),
        )

    def tilt_deg(self) -> float:
        """Angle between the body's up axis and the vertical (deg)."""
        return tilt_from_up_z_deg(float(self.data.xmat[self.robot_body][8]))

    def wheel_angles(self) -> np.ndarray:
        """The six wheel joint angles (rad), left side first: the encoders."""
        return self.data.qpos[self.wheel_qpos].copy()

    def set_wheel_speeds(self, left_m_s: float, right_m_s: float) -> None:
        """Command the rim speed of each side (m/s), clipped to the robot's top speed."""
        top = self.robot.max_speed_m_s
        left = max(-top, min(top, left_m_s)) / self.robot.wheel_radius_m
        right = max(-top, min(top, right_m_s)) / self.robot.wheel_radius_m
        ctrl = self.data.ctrl
        # Scalar stores: this runs at every control tick, and fancy indexing costs more.
        for actuator in self._left_actuators:
            ctrl[actuator] = left
        for actuator in self._right_actuators:
            ctrl[actuator] = right

    def scan_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """Scan origin (3,) and the rotation (3, 3) taking scanner-frame vectors to the world."""
        from afford.geometry import SCANNER_TO_ROBOT

        origin = self.data.site_xpos[self.scan_site].copy()
        body_rot = self.data.xmat[self.scanner_body].reshape(3, 3)
        return origin, body_rot @ SCANNER_TO_ROBOT

    def frozen_mjcf(self) -> str:
        """MJCF of the scene as it stands now, robot left out, every object static where it
        is: the model the scanner casts its rays in (see :mod:`afford.sim.scanner`)."""
        poses = {}
        for body in range(1, self.model.nbody):
            if self.model.body_jntnum[body] and self.model.body(body).name.startswith("obj"):
                name = self.model.body(body).name
                poses[name] = (self.data.xpos[body], self.data.xquat[body])
        return frozen_scene_mjcf(self.scene, self.sim, poses)

    def object_positions(self) -> dict[str, np.ndarray]:
        """World position (3,) of every free object body, by name."""
        out = {}
        for body in range(self.model.nbody):
            name = self.model.body(body).name
            if name.startswith("obj"):
                out[name] = self.data.xpos[body].copy()
        return out
