"""Package version and the versions of everything that changes results."""

from __future__ import annotations

import platform
from importlib import metadata

__version__ = "0.3.0"

_RESULT_CHANGING = ("mujoco", "numpy", "numba", "scikit-learn", "zarr")


def versions() -> dict[str, str]:
    """Versions recorded in every output: afford, Python and the packages that change results.

    Returns
    -------
    dict of str to str
        Package name to version string; ``"absent"`` for a package that is not installed
        (perception and learning run without MuJoCo).
    """
    found = {"afford": __version__, "python": platform.python_version()}
    for name in _RESULT_CHANGING:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "absent"
    return found
