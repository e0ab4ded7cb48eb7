"""afford.sim: scenes as plain data, random scene samplers, the MuJoCo world, scans, behaviours.

Scene files are read and written by :mod:`afford.io.scenes` (``load_scene``, ``save_scene``);
pictures of scenes are drawn by :mod:`afford.sim.plot`.
"""

from afford.sim.samplers import SAMPLERS, sample_scene
from afford.sim.scene import (  # scene data, no MuJoCo
    Box,
    Chair,
    Cylinder,
    Gap,
    HangingBox,
    Part,
    Ramp,
    Room,
    Scene,
    Sphere,
    Start,
    Table,
)

__all__ = [
    "Box",
    "Chair",
    "Cylinder",
    "Gap",
    "HangingBox",
    "Part",
    "Ramp",
    "Room",
    "Scene",
    "Sphere",
    "Start",
    "Table",
    "sample_scene",
    "SAMPLERS",
]
