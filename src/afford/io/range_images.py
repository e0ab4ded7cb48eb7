"""Range images on disk: one ``.npy`` array of float32 metres, raw or down-scaled.

The one loader of range images for every command and library function: a raw
``scanner.raw_shape`` (720 x 720) scan is down-scaled to ``scanner.image_shape`` (360 x 360,
paper 4.1) with :func:`afford.geometry.downscale`; a down-scaled image is read as it is. Ranges
are metres; ``scanner.max_range_m`` means no return.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np

from afford._files import atomic_save_npy, check_writable
from afford.errors import InputError
from afford.geometry import ScannerSpec, downscale
from afford.io.npy import ZIP_MAGIC, read_npy_header

__all__ = ["LoadedRangeImage", "load_range_image", "check_npy_shape", "save_range_image"]


@dataclasses.dataclass(frozen=True)
class LoadedRangeImage:
    """A range image read from disk.

    Attributes
    ----------
    image : ndarray, shape scanner.image_shape (360, 360), float32
        Metres; ``max_range_m`` = no return.
    downscaled : bool
        Whether the file held a raw scan (``scanner.raw_shape``) that was down-scaled.
    input_shape : tuple of int
        The shape of the array in the file.
    """

    image: np.ndarray
    downscaled: bool
    input_shape: tuple[int, ...]


def _check_ranges(data: np.ndarray, field: str) -> None:
    if data.dtype.kind != "f":
        raise InputError(f"{field} dtype", str(data.dtype), "must be float metres")
    # Checked before down-scaling, which would silently drop NaN as "no return".
    bad = ~np.isfinite(data)
    if bad.any():
        raise InputError(
            field,
            f"{int(bad.sum())} pixel(s)",
            "must hold finite ranges (no return reads max_range_m)",
        )
    if (data < 0).any():
        raise InputError(field, f"{int((data < 0).sum())} pixel(s)", "ranges must be >= 0")


def load_range_image(
    path: str | os.PathLike, scanner: ScannerSpec | None = None, *, field: str = "RANGE"
) -> LoadedRangeImage:
    """Read a range image from a ``.npy`` file; a raw scan is down-scaled (paper 4.1).

    Parameters
    ----------
    path : path-like
        A ``.npy`` file holding one 2-D float array of metres.
    scanner : ScannerSpec, optional
        The scanner that took it (the paper's by default): its shapes decide raw or not.
    field : str
        The name of the input in error messages (the CLI argument).

    Returns
    -------
    LoadedRangeImage
        The (360, 360) float32 image and whether it was down-scaled.

    Raises
    ------
    InputError
        Missing or unreadable file, an ``.npz`` archive, not one 2-D float array (checked on the
        header, before the array is read), more pixels than a raw scan, a raw scan with
        non-finite or negative ranges.
    """
    scanner = scanner or ScannerSpec()
    path = Path(path)
    if not path.is_file():
        raise InputError(field, str(path), "does not exist or is not a file")
    check_npy_shape(path, scanner, field=field)
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as error:
        raise InputError(field, str(path), f"is not a readable .npy array ({error})") from None
    shape = tuple(int(n) for n in data.shape)
    if shape == scanner.raw_shape and scanner.raw_shape != scanner.image_shape:
        _check_ranges(data, field)
        image = downscale(data, scanner)
        return LoadedRangeImage(image=image, downscaled=True, input_shape=shape)
    return LoadedRangeImage(image=data, downscaled=False, input_shape=shape)


def check_npy_shape(path: Path, scanner: ScannerSpec, *, field: str = "RANGE") -> None:
    """Read the file's ``.npy`` header and refuse it before any array is allocated.

    Refused: an ``.npz`` archive, a file that is not ``.npy`` (e.g. text), a header that is not
    one 2-D array, or one of more pixels than the scanner's raw scan (``scanner.raw_shape``),
    so a small file claiming a huge shape never reaches ``numpy.load``.

    Raises
    ------
    InputError
        Naming ``field`` and the file.
    """
    try:
        with path.open("rb") as handle:
            if handle.read(len(ZIP_MAGIC)) == ZIP_MAGIC:
                raise InputError(
                    field, str(path), "must hold one array (.npy), not an .npz archive"
                )
            handle.seek(0)
            header = read_npy_header(handle)
    except (OSError, ValueError, EOFError) as error:
        raise InputError(field, str(path), f"is not a readable .npy array ({error})") from None
    if header.dtype.hasobject:
        raise InputError(field, str(path), "holds Python objects, not float metres")
    if len(header.shape) != 2:
        raise InputError(
            field, str(path), f"must hold one 2-D range image, got shape {header.shape}"
        )
    largest = max(math.prod(scanner.raw_shape), math.prod(scanner.image_shape))
    if math.prod(header.shape) > largest:
        raise InputError(
            field,
            str(path),
            f"claims shape {header.shape}, larger than the scanner's raw scan "
            f"{tuple(scanner.raw_shape)}",
        )


def save_range_image(
    path: str | os.PathLike, image: np.ndarray, *, overwrite: bool = False, field: str = "--out"
) -> Path:
    """Write a range image atomically as float32 ``.npy``; refuse to replace a file silently."""
    path = check_writable(path, overwrite=overwrite, field=field)
    return atomic_save_npy(path, np.asarray(image, dtype=np.float32))
