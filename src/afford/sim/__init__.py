"""afford.sim."""

from afford.sim.samplers import SAMPLERS, sample_scene
from afford.sim.scene import (  # scene data, no MuJoCo
    Box,
    Chair,
    Cylinder,
    Gap,
    HangingBox,
    Part,
    Ramp,
    Scene,
    Sphere,
    Table,
    load_scene,
    save_scene,
)

__all__ = [
    "Box",
    "Chair",
    "Cylinder",
    "Gap",
    "HangingBox",
    "Part",
    "Ramp",
    "Scene",
    "Sphere",
    "Table",
    "load_scene",
    "save_scene",
    "sample_scene",
    "SAMPLERS",
]
