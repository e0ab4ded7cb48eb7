"""afford: a mobile robot learns to perceive traversability affordances in 3D range images.

Implements and extends Ugur & Sahin, "Traversability: A Case Study for Learning and
Perceiving Affordances in Robots" (Adaptive Behavior, 2010) on MuJoCo.
"""

from afford._version import __version__, versions
from afford.errors import InputError

__all__ = ["__version__", "versions", "InputError"]
