"""afford: a mobile robot learns to perceive traversability affordances in 3D range images.

Implements and extends Ugur & Sahin, "Traversability: A Case Study for Learning and
Perceiving Affordances in Robots" (Adaptive Behavior, 2010) on MuJoCo.
"""

from afford._version import __version__, versions
from afford.errors import InputError

__all__ = ["__version__", "versions", "InputError"]


def _register_environments() -> None:
    """Register ``afford/Traverse-v0`` with Gymnasium, so that ``gymnasium.make`` finds it
    after ``import afford``. The environment's module is imported only when it is made."""
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        return
    if "afford/Traverse-v0" not in registry:
        # Gymnasium's passive checker wraps the first reset and step: a first reset that
        # raises (a bad option) left it half set up, and every later step raised a TypeError
        # after the step had run. The env checks its own arguments in reset, before any state
        # changes, and tests run gymnasium's check_env on it.
        register(
            id="afford/Traverse-v0",
            entry_point="afford.envs.traverse:TraverseEnv",
            disable_env_checker=True,
        )


_register_environments()
