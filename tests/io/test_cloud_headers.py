"""PCD and PLY headers checked whole before any data is read (issue 27, causes A and B).

Each header line is checked against every other: PCD's SIZE, TYPE and COUNT against FIELDS,
each (TYPE, SIZE) pair, the names, the keywords; PLY's properties and elements named once. Every
refusal is one :class:`~afford.errors.InputError` line naming the file.
"""

from __future__ import annotations

import numpy as np
import pytest

from afford.errors import InputError
from afford.io.clouds import read_cloud


def pcd(**lines: str) -> bytes:
    """A PCD file of two points (ASCII), with header lines replaced (``None``: left out)."""
    header = {
        "VERSION": "0.7",
        "FIELDS": "x y z",
        "SIZE": "4 4 4",
        "TYPE": "F F F",
        "COUNT": "1 1 1",
        "WIDTH": "2",
        "HEIGHT": "1",
        "VIEWPOINT": "0 0 0 1 0 0 0",
        "POINTS": "2",
        "DATA": "ascii",
    }
    body = lines.pop("body", "1 2 3\n4 5 6\n")
    header.update(lines)
    text = "".join(f"{key} {value}\n" for key, value in header.items() if value is not None)
    return (text + body).encode()


PCD_CASES = {
    "SIZE shorter than FIELDS": (pcd(SIZE="4 4"), "SIZE has 2 values for 3 FIELDS"),
    "SIZE longer than FIELDS": (pcd(SIZE="4 4 4 4"), "SIZE has 4 values for 3 FIELDS"),
    "TYPE shorter than FIELDS": (pcd(TYPE="F F"), "TYPE has 2 values for 3 FIELDS"),
    "COUNT longer than FIELDS": (pcd(COUNT="1 1 1 1"), "COUNT has 4 values for 3 FIELDS"),
    "SIZE 3": (pcd(SIZE="4 3 4"), "field 'y' has TYPE F SIZE 3, no number type"),
    "float of 2 bytes": (pcd(SIZE="4 4 2"), "TYPE F SIZE 2"),
    "SIZE 0": (pcd(SIZE="4 0 4"), "SIZE '4 0 4' must be integers >= 1"),
    "SIZE not a number": (pcd(SIZE="4 four 4"), "must be integers"),
    "COUNT 0": (pcd(COUNT="1 0 1"), "COUNT '1 0 1' must be integers >= 1"),
    "COUNT 2 for x": (
        pcd(COUNT="2 1 1", body="1 1 2 3\n4 4 5 6\n"),
        "field x has COUNT 2; x, y, z hold one value each",
    ),
    "a field named twice": (
        pcd(FIELDS="x y z x", SIZE="4 4 4 4", TYPE="F F F F", COUNT="1 1 1 1"),
        "field 'x' is named twice",
    ),
    "a field name pypcd4 would cut": (
        pcd(FIELDS="x y z a/b", SIZE="4 4 4 4", TYPE="F F F F", COUNT="1 1 1 1"),
        "field name 'a/b'",
    ),
    "integer x": (pcd(TYPE="I F F"), "x is int32"),
    "SIZE given twice": (pcd(SIZE="4 4 4\nSIZE 8 8 8"), "SIZE is given twice"),
    "unknown keyword": (pcd(VERSION="0.7\nCOLOUR red"), "unknown keyword 'COLOUR'"),
    "lowercase keyword": (pcd(VERSION="0.7\nfields x y z"), "unknown keyword 'fields'"),
    "no SIZE line": (pcd(SIZE=None), "no SIZE line"),
    "no FIELDS value": (pcd(FIELDS=""), "FIELDS names no field"),
    "two WIDTHs": (pcd(WIDTH="2 2"), "WIDTH must be one integer"),
    "negative HEIGHT": (pcd(HEIGHT="-1"), "HEIGHT '-1' must be integers >= 0"),
    "VERSION 0.6": (pcd(VERSION="0.6"), "VERSION '0.6' is not 0.7"),
    "short VIEWPOINT": (pcd(VIEWPOINT="0 0 0"), "VIEWPOINT must hold 7 numbers"),
    "unknown DATA": (pcd(DATA="binary_lzma"), "DATA 'binary_lzma' is not ascii"),
    "POINTS not WIDTH x HEIGHT": (pcd(POINTS="3"), "POINTS 3 is not WIDTH x HEIGHT 2 x 1"),
    "ascii rows fewer than POINTS": (pcd(body="1 2 3\n"), "is truncated"),
    "ascii rows more than POINTS": (
        pcd(body="1 2 3\n4 5 6\n7 8 9\n10 11 12\n"),
        "PCD data holds 4 points; its header says 2",
    ),
    "ascii rows too wide": (pcd(body="1 2 3 4\n5 6 7 8\n"), "PCD data cannot be decoded"),
    "ascii text for numbers": (pcd(body="a b c\nd e f\n"), "PCD data cannot be decoded"),
    "corrupt LZF block": (
        pcd(DATA="binary_compressed", body="") + np.array([16, 24], "<u4").tobytes() + b"\xff" * 16,
        "PCD data cannot be decoded",
    ),
}


@pytest.mark.parametrize("content, reason", PCD_CASES.values(), ids=PCD_CASES.keys())
def test_a_pcd_header_whose_lines_disagree_is_refused_in_one_line(tmp_path, content, reason):
    (tmp_path / "bad.pcd").write_bytes(content)
    with pytest.raises(InputError) as error:
        read_cloud(tmp_path / "bad.pcd")
    text = str(error.value)
    assert "\n" not in text and text.startswith("INPUT") and "bad.pcd" in text
    assert reason in text, text


def test_pcd_padding_fields_and_counts_beyond_xyz_are_read(tmp_path):
    """``_`` (padding, PCL's) may repeat; a field other than x, y, z may hold several values."""
    content = pcd(
        FIELDS="x y z _ _ normal",
        SIZE="4 4 4 1 1 4",
        TYPE="F F F U U F",
        COUNT="1 1 1 1 1 3",
        body="1 2 3 0 0 0 0 1\n4 5 6 0 0 1 0 0\n",
    )
    (tmp_path / "ok.pcd").write_bytes(content)
    cloud = read_cloud(tmp_path / "ok.pcd")
    np.testing.assert_array_equal(cloud.points, [[1, 2, 3], [4, 5, 6]])
    assert cloud.fields == ("x", "y", "z", "_", "_", "normal")


PLY_HEAD = "ply\nformat ascii 1.0\nelement vertex 1\n"
PLY_CASES = {
    "a property named twice": (
        PLY_HEAD + "property float x\nproperty float x\nproperty float y\nproperty float z\n",
        "property 'x' of element 'vertex' is named twice",
    ),
    "a list property named as a scalar one": (
        PLY_HEAD + "property float x\nproperty float y\nproperty float z\n"
        "property list uchar int z\n",
        "property 'z' of element 'vertex' is named twice",
    ),
    "an element declared twice": (
        PLY_HEAD + "property float x\nelement vertex 1\nproperty float y\n",
        "element 'vertex' is declared twice",
    ),
    "a vertex of no property": (
        "ply\nformat ascii 1.0\nelement vertex 1\n",
        "vertex element has no property",
    ),
}


@pytest.mark.parametrize("header, reason", PLY_CASES.values(), ids=PLY_CASES.keys())
def test_a_ply_header_naming_a_thing_twice_is_refused_in_one_line(tmp_path, header, reason):
    (tmp_path / "bad.ply").write_bytes((header + "end_header\n1 2 3 4\n").encode())
    with pytest.raises(InputError) as error:
        read_cloud(tmp_path / "bad.ply")
    text = str(error.value)
    assert "\n" not in text and "bad.ply" in text and reason in text, text


def test_end_header_in_a_comment_does_not_end_the_ply_header(tmp_path):
    header = (
        "ply\nformat ascii 1.0\ncomment end_header is the last line\nelement vertex 1\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n"
    )
    (tmp_path / "ok.ply").write_bytes(header.encode())
    np.testing.assert_array_equal(read_cloud(tmp_path / "ok.ply").points, [[1, 2, 3]])
