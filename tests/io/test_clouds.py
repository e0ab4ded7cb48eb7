"""Point-cloud files: .npy / .npz, PLY (ASCII, binary both byte orders; checked against files
plyfile writes), PCD (ASCII, binary, binary_compressed, through pypcd4); bad files refused."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from afford.errors import InputError
from afford.io.clouds import read_cloud

RNG = np.random.default_rng(0)
POINTS = RNG.normal(size=(500, 3)).astype(np.float32)
POINTS[7] = np.nan  # a no-return point, kept as written


def one_line(error: pytest.ExceptionInfo) -> str:
    text = str(error.value)
    assert "\n" not in text
    return text


def vertices(points: np.ndarray = POINTS, xyz: str = "f4") -> np.ndarray:
    out = np.empty(len(points), [("x", xyz), ("y", xyz), ("z", xyz), ("intensity", "u1")])
    out["x"], out["y"], out["z"] = points.T
    out["intensity"] = 3
    return out


# -- .npy / .npz --------------------------------------------------------------------------------


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_npy_clouds_plain_organised_and_structured(tmp_path, dtype):
    np.save(tmp_path / "plain.npy", POINTS.astype(dtype))
    cloud = read_cloud(tmp_path / "plain.npy")
    assert cloud.points.dtype == dtype and cloud.shape == (500,) and cloud.format == "npy"
    np.testing.assert_array_equal(cloud.points, POINTS.astype(dtype))
    np.save(tmp_path / "organised.npy", POINTS.astype(dtype).reshape(20, 25, 3))
    cloud = read_cloud(tmp_path / "organised.npy")
    assert cloud.shape == (20, 25)
    np.testing.assert_array_equal(cloud.points, POINTS.astype(dtype))
    np.save(tmp_path / "structured.npy", vertices(xyz=np.dtype(dtype).str))
    cloud = read_cloud(tmp_path / "structured.npy")
    assert cloud.fields == ("x", "y", "z", "intensity")
    np.testing.assert_array_equal(cloud.points, POINTS.astype(dtype))


def test_npz_clouds(tmp_path):
    np.savez(tmp_path / "one.npz", cloud=POINTS)
    np.savez(tmp_path / "named.npz", points=POINTS, colour=np.zeros(500))
    np.savez_compressed(tmp_path / "xyz.npz", x=POINTS[:, 0], y=POINTS[:, 1], z=POINTS[:, 2])
    for name in ("one.npz", "named.npz", "xyz.npz"):
        np.testing.assert_array_equal(read_cloud(tmp_path / name).points, POINTS)
    np.savez(tmp_path / "other.npz", a=POINTS, b=POINTS)
    with pytest.raises(InputError, match="'points', or 'x', 'y', 'z'"):
        read_cloud(tmp_path / "other.npz")


class _Trap:
    """Unpickling it writes a file: the proof that a reader unpickled."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (str(self.path), "w"))


def test_an_object_npy_is_refused_without_unpickling(tmp_path):
    trap = tmp_path / "unpickled"
    np.save(tmp_path / "objects.npy", np.array([_Trap(trap), 1], dtype=object), allow_pickle=True)
    assert not trap.exists()
    with pytest.raises(InputError, match="Python objects .refused without unpickling.") as error:
        read_cloud(tmp_path / "objects.npy")
    one_line(error)
    assert not trap.exists()
    with open(tmp_path / "zipped.npz", "wb") as handle:  # the same inside an .npz
        np.savez(handle, points=np.array([_Trap(trap)], dtype=object))
    with pytest.raises(InputError, match="Python objects"):
        read_cloud(tmp_path / "zipped.npz")
    assert not trap.exists()
    assert pickle  # (the module the trap relies on)


def test_npy_clouds_refused(tmp_path):
    cases = {
        "ints.npy": (np.zeros((5, 3), np.int32), "float32 or float64"),
        "shape.npy": (np.zeros((5, 4), np.float32), "not a cloud"),
        "no_z.npy": (np.zeros(5, [("x", "f4"), ("y", "f4")]), "missing z"),
        "int_x.npy": (np.zeros(5, [("x", "i4"), ("y", "f4"), ("z", "f4")]), "x is int32"),
    }
    for name, (array, reason) in cases.items():
        np.save(tmp_path / name, array)
        with pytest.raises(InputError) as error:
            read_cloud(tmp_path / name)
        assert reason in one_line(error), name
    with open(tmp_path / "huge.npy", "wb") as handle:
        header = {"descr": "<f4", "fortran_order": False, "shape": (10**9, 3)}
        np.lib.format.write_array_header_1_0(handle, header)
        handle.write(bytes(64))
    with pytest.raises(InputError, match="more than the file holds"):
        read_cloud(tmp_path / "huge.npy")
    (tmp_path / "text.npy").write_text("1 2 3\n")
    with pytest.raises(InputError, match="not a readable .npy"):
        read_cloud(tmp_path / "text.npy")
    with pytest.raises(InputError, match="does not exist"):
        read_cloud(tmp_path / "missing.ply")
    (tmp_path / "cloud.xyz").write_text("1 2 3\n")
    with pytest.raises(InputError, match="not a cloud file"):
        read_cloud(tmp_path / "cloud.xyz")


# -- PLY ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "byte_order"), [(True, "="), (False, "<"), (False, ">")], ids=["ascii", "le", "be"]
)
@pytest.mark.parametrize("xyz", ["f4", "f8"])
def test_ply_files_written_by_plyfile(tmp_path, text, byte_order, xyz):
    from plyfile import PlyData, PlyElement

    faces = np.empty(2, [("vertex_indices", "i4", (3,))])
    faces["vertex_indices"] = [[0, 1, 2], [1, 2, 3]]
    data = PlyData(
        [PlyElement.describe(vertices(xyz=xyz), "vertex"), PlyElement.describe(faces, "face")],
        text=text,
        byte_order=byte_order,
        comments=["written by plyfile"],
    )
    data.write(tmp_path / "cloud.ply")
    cloud = read_cloud(tmp_path / "cloud.ply")
    assert cloud.fields == ("x", "y", "z", "intensity")
    assert cloud.format == "ply " + {True: "ascii"}.get(
        text, {"<": "binary_little_endian", ">": "binary_big_endian"}.get(byte_order)
    )
    np.testing.assert_array_equal(cloud.points, POINTS.astype(xyz))


def ply(header: str, body: bytes = b"") -> bytes:
    return header.encode() + body


ASCII_HEADER = "ply\nformat ascii 1.0\ncomment hand-made\nelement vertex 2\n"


def test_hand_made_ply_files(tmp_path):
    """Elements before the vertices are skipped (ASCII lines, fixed-size binary rows)."""
    (tmp_path / "a.ply").write_bytes(
        ply(
            "ply\nformat ascii 1.0\nelement camera 1\nproperty float f\nelement vertex 2\n"
            "property double x\nproperty double y\nproperty double z\nend_header\n",
            b"0.5\n1 2 3\n4 5 6\n",
        )
    )
    np.testing.assert_array_equal(read_cloud(tmp_path / "a.ply").points, [[1, 2, 3], [4, 5, 6]])
    rows = np.array(
        [(1.0, 2.0, 3.0), (4.0, 5.0, 6.0)], dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    )
    (tmp_path / "b.ply").write_bytes(
        ply(
            "ply\nformat binary_little_endian 1.0\nelement camera 1\nproperty uchar a\n"
            "property short b\nelement vertex 2\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n",
            bytes(3) + rows.tobytes(),
        )
    )
    np.testing.assert_array_equal(read_cloud(tmp_path / "b.ply").points, [[1, 2, 3], [4, 5, 6]])


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (b"PLY\nformat ascii 1.0\nend_header\n", "first line is not 'ply'"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no 'end_header'"),
        (b"ply\nelement vertex 1\nproperty float x\nend_header\n1\n", "no 'format' line"),
        (b"ply\nformat ascii 2.0\nend_header\n", "line 2"),
        (b"ply\nformat ascii 1.0\nelement vertex many\nend_header\n", "line 3"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty flaot x\nend_header\n", "'flaot'"),
        (b"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any element"),
        (b"ply\nformat ascii 1.0\nelement face 1\nend_header\n", "no 'vertex' element"),
        (
            ASCII_HEADER.encode() + b"property list uchar int i\nend_header\n1 0\n1 0\n",
            "list property",
        ),
        (
            ASCII_HEADER.encode() + b"property float a\nproperty float b\nend_header\n1 2\n3 4\n",
            "missing x, y, z",
        ),
        (
            ASCII_HEADER.encode() + b"property int x\nproperty int y\nproperty int z\n"
            b"end_header\n1 2 3\n4 5 6\n",
            "x is int32",
        ),
        (
            ASCII_HEADER.encode() + b"property float x\nproperty float y\nproperty float z\n"
            b"end_header\n1 2 3\n",
            "truncated",
        ),
        (
            ASCII_HEADER.encode() + b"property float x\nproperty float y\nproperty float z\n"
            b"end_header\n1 2 3\n4 5 six\n",
            "other than numbers",
        ),
        (
            b"ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
            b"property float y\nproperty float z\nend_header\n" + bytes(100),
            "truncated: 1000 vertices need 12000 bytes, 100 are there",
        ),
    ],
)
def test_bad_ply_files_are_refused_with_one_line(tmp_path, content, reason):
    (tmp_path / "bad.ply").write_bytes(content)
    with pytest.raises(InputError) as error:
        read_cloud(tmp_path / "bad.ply")
    assert reason in one_line(error)


# -- PCD ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("encoding", ["ascii", "binary", "binary_compressed"])
def test_pcd_files_written_by_pypcd4(tmp_path, encoding):
    from pypcd4 import Encoding, PointCloud

    intensity = np.arange(500, dtype=np.float32)[:, None]
    points = POINTS.copy()
    if encoding == "binary_compressed":
        points[:250] = 1.0  # compressible (pypcd4 writes incompressible data as binary)
    cloud = PointCloud.from_xyzi_points(np.hstack([points, intensity]))
    cloud.save(tmp_path / "cloud.pcd", encoding=Encoding(encoding))
    assert f"DATA {encoding}\n".encode() in (tmp_path / "cloud.pcd").read_bytes()[:300]
    read = read_cloud(tmp_path / "cloud.pcd")
    assert read.format == f"pcd {encoding}" and read.fields == ("x", "y", "z", "intensity")
    if encoding == "ascii":  # pypcd4 writes ten decimals
        np.testing.assert_allclose(read.points, points, atol=1e-9)
    else:
        np.testing.assert_array_equal(read.points, points)


def pcd_header(fields="x y z", size="4 4 4", kind="F F F", count="1 1 1", width=2, height=1,
               points=2, data="ascii") -> bytes:  # fmt: skip
    return (
        f"# .PCD v0.7\nVERSION 0.7\nFIELDS {fields}\nSIZE {size}\nTYPE {kind}\nCOUNT {count}\n"
        f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points}\nDATA {data}\n"
    ).encode()


def test_an_organised_pcd_keeps_its_shape(tmp_path):
    body = np.arange(12, dtype="<f8").tobytes()
    (tmp_path / "o.pcd").write_bytes(
        pcd_header(size="8 8 8", width=2, height=2, points=4, data="binary") + body * 2
    )
    read = read_cloud(tmp_path / "o.pcd")
    assert read.shape == (2, 2) and read.points.dtype == np.float64
    np.testing.assert_array_equal(read.points[:2], [[0, 1, 2], [3, 4, 5]])


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (pcd_header(fields="a b c") + b"1 2 3\n4 5 6\n", "needs fields x, y, z"),
        (pcd_header(kind="I I I") + b"1 2 3\n4 5 6\n", "x is int32"),
        (pcd_header(kind="Q Q Q"), "malformed PCD header"),
        (pcd_header(points=3), "is not WIDTH x HEIGHT"),
        (pcd_header(data="binary") + bytes(10), "truncated: 2 points need 24 bytes, 10 are there"),
        (pcd_header(width=10**9, points=10**9, data="binary") + bytes(24), "truncated"),
        (
            pcd_header(data="binary_compressed") + b"\x05\x00\x00\x00\xff\xff\xff\x7f" + bytes(5),
            "compressed sizes",
        ),
        (b"VERSION 0.7\nFIELDS x y z\n", "no DATA line"),
    ],
)
def test_bad_pcd_files_are_refused_with_one_line(tmp_path, content, reason):
    (tmp_path / "bad.pcd").write_bytes(content)
    with pytest.raises(InputError) as error:
        read_cloud(tmp_path / "bad.pcd")
    assert reason in one_line(error)
