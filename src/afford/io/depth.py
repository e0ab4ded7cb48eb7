"""Depth image files: a 16-bit PNG of millimetres (REP-118 ``16UC1``), read through Pillow.

The format only: the pixels come back as stored (uint16 millimetres, 0 = invalid); turning them
into metres and into the model's range image is :mod:`afford.sensors.depth`'s.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from afford.errors import InputError
from afford.sensors.spec import MAX_DEPTH_PIXELS

__all__ = ["read_depth_png"]


def read_depth_png(path: str | os.PathLike, *, field: str = "INPUT") -> np.ndarray:
    """A 16-bit single-channel PNG (``16UC1`` millimetres) as a uint16 array, through Pillow.

    Raises
    ------
    InputError
        Not a readable PNG, or not 16-bit greyscale (an 8-bit or colour PNG holds no depth).
    """
    from PIL import Image

    path = Path(path)
    try:
        with Image.open(path) as image:
            mode = image.mode
            if image.format != "PNG":
                raise InputError(field, str(path), f"is a {image.format} image, not a PNG")
            if mode not in ("I;16", "I;16B", "I;16L"):
                raise InputError(
                    f"{field} dtype",
                    f"{path.name}: PNG mode {mode}",
                    "a depth PNG must be 16-bit greyscale (16UC1 millimetres)",
                )
            if image.width * image.height > MAX_DEPTH_PIXELS:
                raise InputError(field, str(path), f"has more than {MAX_DEPTH_PIXELS} pixels")
            return np.asarray(image).astype(np.uint16)
    except InputError:
        raise
    except (OSError, ValueError, Image.DecompressionBombError) as error:
        raise InputError(field, str(path), f"is not a readable PNG ({error})") from None
