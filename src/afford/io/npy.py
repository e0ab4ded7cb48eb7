"""The header of a NumPy ``.npy`` array, read before the array so that nothing huge is allocated.

A ``.npy`` header states the array's dtype and shape; ``numpy.load`` allocates that much memory
before it reads the data, so a 100-byte file claiming a shape of 10^12 elements ends in a
``MemoryError``. The loaders of range images and model files read the header first with
:func:`read_npy_header` and refuse an unexpected shape or a data size that disagrees with the
file's before calling NumPy.
"""

from __future__ import annotations

import dataclasses
import math
import tokenize
from typing import BinaryIO

import numpy as np
from numpy.lib import format as npy_format

__all__ = ["NpyHeader", "ZIP_MAGIC", "read_npy_header"]

#: The first bytes of a zip archive (an ``.npz`` file).
ZIP_MAGIC = b"PK\x03\x04"


@dataclasses.dataclass(frozen=True)
class NpyHeader:
    """What a ``.npy`` header claims.

    Attributes
    ----------
    shape : tuple of int
    dtype : numpy.dtype
    fortran_order : bool
    offset : int
        Bytes from the start of the array's file to its data.
    """

    shape: tuple[int, ...]
    dtype: np.dtype
    fortran_order: bool
    offset: int

    @property
    def nbytes(self) -> int:
        """Bytes of data the header claims (``prod(shape) * itemsize``), as a Python int."""
        return math.prod(self.shape) * self.dtype.itemsize


def read_npy_header(handle: BinaryIO) -> NpyHeader:
    """Read the header of the ``.npy`` data at ``handle``'s position; allocate nothing else.

    Raises
    ------
    ValueError
        If the bytes do not start with NumPy's magic string or the header is malformed (the
        message says which, without NumPy's advice about pickles).
    """
    start = handle.tell()
    if handle.read(len(npy_format.MAGIC_PREFIX)) != npy_format.MAGIC_PREFIX:
        raise ValueError("not a NumPy .npy file (no NumPy header)")
    version = tuple(handle.read(2))
    try:
        if version == (1, 0):
            shape, fortran, dtype = npy_format.read_array_header_1_0(handle)
        elif version in ((2, 0), (3, 0)):
            shape, fortran, dtype = npy_format.read_array_header_2_0(handle)
        else:
            raise ValueError(f"unsupported .npy format version {version}")
    except (SyntaxError, TypeError, KeyError, tokenize.TokenError) as error:
        # NumPy tokenizes the header's dict before it parses it: an unclosed bracket there
        # fails in ``tokenize``, not as a ValueError.
        raise ValueError(f"malformed .npy header ({type(error).__name__})") from None
    offset = handle.tell() - start
    return NpyHeader(
        shape=tuple(int(n) for n in shape), dtype=dtype, fortran_order=bool(fortran), offset=offset
    )
