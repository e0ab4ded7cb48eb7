"""Depth image files: a 16-bit PNG reads as its millimetres; other PNGs and non-PNGs are
refused in one line (what the pixels become: tests/sensors/test_depth.py)."""

from __future__ import annotations

import numpy as np
import pytest

from afford.errors import InputError
from afford.io.depth import read_depth_png


def test_a_16_bit_png_is_read_and_others_are_refused(tmp_path):
    from PIL import Image

    mm = (np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000 + 7).astype(np.uint16)
    Image.fromarray(mm).save(tmp_path / "depth.png")
    read = read_depth_png(tmp_path / "depth.png")
    assert read.dtype == np.uint16
    np.testing.assert_array_equal(read, mm)
    Image.fromarray(mm.astype(np.uint8)).save(tmp_path / "grey8.png")
    Image.fromarray(np.zeros((3, 4, 3), np.uint8)).save(tmp_path / "rgb.png")
    for name, mode in (("grey8.png", "mode L"), ("rgb.png", "mode RGB")):
        with pytest.raises(InputError, match="16-bit greyscale") as error:
            read_depth_png(tmp_path / name)
        assert mode in str(error.value)
    (tmp_path / "text.png").write_text("not a picture")
    with pytest.raises(InputError, match="not a readable PNG"):
        read_depth_png(tmp_path / "text.png")
