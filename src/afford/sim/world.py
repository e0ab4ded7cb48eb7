"""The runtime world: a compiled scene with the robot in it, read through named accessors.

The model comes from :func:`afford.sim.build.world_spec` (a ``mujoco.MjSpec`` composed of the
robot, the floor and the scene's objects); this module steps it, saves and restores its state
and measures the robot. The scanner casts its rays in :meth:`World.static_copy`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import mujoco
import numpy as np

from afford.control.attitude import quat_yaw_deg, tilt_from_up_z_deg
from afford.sim.build import FreePoses, static_scene_spec, world_spec
from afford.sim.robot import WHEEL_NAMES, RobotSpec
from afford.sim.settings import SimConfig

__all__ = ["Pose", "SimConfig", "World"]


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
        #: The model spec the world was compiled from.
        self.spec = world_spec(scene, self.robot, self.sim)
        self.model = self.spec.compile()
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
        # The wheel commands run at every control tick: plain floats and a view of ctrl per
        # side (MuJoCo restores states into the same arrays, so the views stay valid).
        self._top_speed = float(self.robot.max_speed_m_s)
        self._wheel_radius = float(self.robot.wheel_radius_m)
        self._side_ctrl = [
            _ctrl_view(self.data.ctrl, self.wheel_actuators[:3]),
            _ctrl_view(self.data.ctrl, self.wheel_actuators[3:]),
        ]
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
        top, radius = self._top_speed, self._wheel_radius
        left_ctrl, right_ctrl = self._side_ctrl
        left_ctrl.fill(max(-top, min(top, left_m_s)) / radius)
        right_ctrl.fill(max(-top, min(top, right_m_s)) / radius)

    def scan_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """Scan origin (3,) and the rotation (3, 3) taking scanner-frame vectors to the world."""
        from afford.geometry import SCANNER_TO_ROBOT

        origin = self.data.site_xpos[self.scan_site].copy()
        body_rot = self.data.xmat[self.scanner_body].reshape(3, 3)
        return origin, body_rot @ SCANNER_TO_ROBOT

    def free_object_poses(self) -> FreePoses:
        """World position (3,) and quaternion (4,) of every free object body, by name (copies)."""
        poses = {}
        for body in range(1, self.model.nbody):
            name = self.model.body(body).name
            if self.model.body_jntnum[body] and name.startswith("obj"):
                poses[name] = (self.data.xpos[body].copy(), self.data.xquat[body].copy())
        return poses

    def static_copy(self) -> mujoco.MjSpec:
        """The scene as it stands now, robot left out, every object static where it is: the
        spec the scanner casts its rays in (see :mod:`afford.sim.scanner`), built by the same
        functions as this world's."""
        return static_scene_spec(self.scene, self.sim, self.free_object_poses())

    def object_positions(self) -> dict[str, np.ndarray]:
        """World position (3,) of every free object body, by name."""
        out = {}
        for body in range(self.model.nbody):
            name = self.model.body(body).name
            if name.startswith("obj"):
                out[name] = self.data.xpos[body].copy()
        return out


class _Scatter:
    """``fill`` of scattered entries of an array (where a side's actuators are not adjacent)."""

    def __init__(self, array: np.ndarray, indices: list[int]) -> None:
        self.array, self.indices = array, indices

    def fill(self, value: float) -> None:
        for index in self.indices:
            self.array[index] = value


def _ctrl_view(ctrl: np.ndarray, actuators: np.ndarray) -> Any:
    """Something with ``fill(value)`` that writes ``ctrl`` at ``actuators``: a view (fastest)
    when they are adjacent and ascending."""
    ids = [int(a) for a in actuators]
    if ids == list(range(ids[0], ids[0] + len(ids))):
        return ctrl[ids[0] : ids[0] + len(ids)]
    return _Scatter(ctrl, ids)
