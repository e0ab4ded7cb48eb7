"""afford.control: controllers that turn measured numbers into decisions and wheel commands,
with no simulator.

:mod:`afford.control.move` is the controller of the move behaviours (rotate in place, drive
straight, stop when stuck, tipped or fallen); :mod:`afford.control.attitude` the angles it reads.
:mod:`afford.control.policies` holds the navigation controllers (aggressive, cautious, and the
avoid, random and oracle baselines: an :class:`Observation` in, a :class:`Decision` out), and
:mod:`afford.control.corridor` the obstacle avoider's view of a range image.
"""

from afford.control.corridor import BodyShape, CorridorConfig, body_shape, corridor_blocked
from afford.control.policies import (
    CONTROLLER_NAMES,
    PRIORITY,
    RECOVERY_DEG,
    AggressiveController,
    AvoidController,
    CautiousController,
    Controller,
    Decision,
    Observation,
    OracleController,
    RandomController,
    make_controller,
)

__all__ = [
    "CONTROLLER_NAMES",
    "PRIORITY",
    "RECOVERY_DEG",
    "AggressiveController",
    "AvoidController",
    "BodyShape",
    "CautiousController",
    "Controller",
    "CorridorConfig",
    "Decision",
    "Observation",
    "OracleController",
    "RandomController",
    "body_shape",
    "corridor_blocked",
    "make_controller",
]
