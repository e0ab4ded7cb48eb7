"""Predictions from real-sensor input: the coverage's unknowns, and ``afford predict`` /
``afford convert`` on clouds (PLY, PCD), depth images and bags (ROS 2 sqlite3 and MCAP, ROS 1)
made from one simulated scan: the same seven predictions as its range image."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from _bag_writers import (
    IMAGE,
    POINTCLOUD2,
    camera_info,
    depth_image,
    pointcloud2,
    typestore_for,
    write_bag,
    write_cloud_bag,
)

from afford.cli import main
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, points, valid_mask
from afford.io.models import load_model
from afford.perception import FeatureConfig, feature_blindness, feature_table
from afford.sensors.clouds import range_image_from_points
from afford.sensors.frames import FieldOfView, SensorPose

SPEC = ScannerSpec()
MODEL = Path(__file__).resolve().parents[1] / "fixtures" / "v020" / "model20.npz"
FULL = "-90,90,-90,90"  # --fov: the scanner's whole field (a simulated scan's sky is no return)


@pytest.fixture(scope="module")
def scan_image():
    from afford.sim import sample_scene
    from afford.sim.scanner import scan
    from afford.sim.world import World

    return scan(World(sample_scene("clutter", seed=3)), seed=1)


@pytest.fixture(scope="module")
def cloud(scan_image):
    """The scan's returns as float32 points in the sensor frame (as files and bags hold them)."""
    p = points(scan_image, SPEC)[valid_mask(scan_image, SPEC)] @ SCANNER_TO_ROBOT.T
    return p.astype(np.float32)


@pytest.fixture(scope="module")
def expected(scan_image):
    predicted, margins = load_model(MODEL).predict_image(scan_image, return_margins=True)
    return predicted.tolist(), margins


def run(argv, capsys):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return captured.out


# -- unknown where the sensor did not look ------------------------------------------------------


def test_feature_blindness_is_the_pixels_each_feature_reads():
    """Against a per-pixel mask of what each feature reads (the normals' neighbours, n up and
    n left), on random holes."""
    config = FeatureConfig()
    table, n = feature_table(config), config.neighbour_px
    rng = np.random.default_rng(0)
    for _ in range(3):
        uncovered = np.zeros(config.image_shape, bool)
        uncovered[rng.integers(0, 360, 25), rng.integers(0, 360, 25)] = True
        blind = feature_blindness(uncovered, config)
        for i in rng.choice(table.size, 150, replace=False):
            r0, r1, c0, c1 = (int(table[k][i]) for k in ("row0", "row1", "col0", "col1"))
            reads = np.zeros(config.image_shape, bool)
            if table["group"][i] == "distance":
                reads[r0:r1, c0:c1] = True
            else:
                r, c = np.mgrid[max(r0, n) : r1, max(c0, n) : c1]
                reads[r, c] = reads[r - n, c] = reads[r, c - n] = True
            assert blind[i] == (uncovered & reads).any(), table["name"][i]


def test_a_hole_makes_exactly_the_behaviours_that_read_it_unknown(scan_image, expected):
    model = load_model(MODEL)
    full = np.ones(SPEC.image_shape, bool)
    predicted, margins = model.predict_image(scan_image, coverage=full, return_margins=True)
    assert predicted.tolist() == expected[0] and not predicted.mask.any()
    np.testing.assert_array_equal(margins.data, expected[1])
    # A hole in the one cell the first behaviour's first feature reads.
    first = int(model.selected_features_[0][0])
    row0, row1, col0, col1 = (
        int(feature_table()[k][first]) for k in ("row0", "row1", "col0", "col1")
    )
    hole = full.copy()
    hole[(row0 + row1) // 2, (col0 + col1) // 2] = False
    reads = [
        bool(feature_blindness(~hole, FeatureConfig())[s].any()) for s in model.selected_features_
    ]
    predicted = model.predict_image(scan_image, coverage=hole)
    assert reads[0] and predicted.mask.tolist() == reads
    assert [v for v, r in zip(predicted.tolist(), reads, strict=True) if not r] == [
        v for v, r in zip(expected[0], reads, strict=True) if not r
    ]
    assert model.predict_image(scan_image, coverage=~full).mask.all()


# -- the command on files -----------------------------------------------------------------------


def test_predict_a_cloud_file_ply_pcd_npy(tmp_path, cloud, expected, capsys):
    from plyfile import PlyData, PlyElement
    from pypcd4 import Encoding, PointCloud

    rows = np.empty(len(cloud), [("x", "f4"), ("y", "f4"), ("z", "f4")])
    rows["x"], rows["y"], rows["z"] = cloud.T
    PlyData([PlyElement.describe(rows, "vertex")], text=False).write(tmp_path / "scan.ply")
    PointCloud.from_xyz_points(cloud).save(tmp_path / "scan.pcd", encoding=Encoding.BINARY)
    np.save(tmp_path / "scan_cloud.npy", cloud)
    for name in ("scan.ply", "scan.pcd", "scan_cloud.npy"):
        out = run(["predict", MODEL, tmp_path / name, "--fov", FULL, "--json"], capsys)
        result = json.loads(out)
        assert [row["afforded"] for row in result["behaviours"]] == expected[0], name
        assert result["kind"] == "cloud" and result["coverage_fraction"] == 1.0
    # Without the field of view, the scan's empty sky is not taken as seen: nothing is known.
    result = json.loads(run(["predict", MODEL, tmp_path / "scan.ply", "--json"], capsys))
    assert [row["afforded"] for row in result["behaviours"]] == [None] * 7
    assert result["coverage_fraction"] < 0.8


def test_predict_writes_one_line_and_a_picture_and_convert_the_image(
    tmp_path, cloud, scan_image, expected, capsys
):
    np.save(tmp_path / "scan.npy", cloud)
    run(
        ["predict", MODEL, tmp_path / "scan.npy", "--fov", FULL, "--out", tmp_path / "p.jsonl"]
        + ["--png", tmp_path / "p.png"],
        capsys,
    )
    (line,) = (tmp_path / "p.jsonl").read_text().splitlines()
    record = json.loads(line)
    assert record["afforded"] == expected[0] and record["stamp_ns"] is None
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    run(["convert", tmp_path / "scan.npy", "--out", tmp_path / "range.npy", "--fov", FULL], capsys)
    np.testing.assert_array_max_ulp(np.load(tmp_path / "range.npy"), scan_image, maxulp=1)
    # The old form is unchanged: a range image, --png a picture file; --out adds its line.
    out = run(
        ["predict", MODEL, tmp_path / "range.npy", "--png", tmp_path / "old.png", "--json"], capsys
    )
    assert set(json.loads(out)) >= {"model", "image", "behaviours", "n_features_computed", "png"}
    assert (tmp_path / "old.png").is_file()
    run(["predict", MODEL, tmp_path / "range.npy", "--out", tmp_path / "r.jsonl"], capsys)
    (line,) = (tmp_path / "r.jsonl").read_text().splitlines()
    assert json.loads(line)["afforded"] == expected[0] and json.loads(line)["coverage"] == 1.0


def test_the_sensor_pose_is_given_on_the_robot(tmp_path, cloud, capsys):
    """--sensor-pose is the sensor's pose in the robot frame; the model's scanner sits at
    (0.14, 0, 0.40) on the paper's robot, so that pose is no move at all."""
    np.save(tmp_path / "scan.npy", cloud)
    out = tmp_path / "at_scanner.npy"
    run(
        [
            "convert",
            tmp_path / "scan.npy",
            "--out",
            out,
            "--sensor-pose",
            "0.14,0,0.4,0,0,0",
            "--fov",
            FULL,
        ],
        capsys,
    )
    np.testing.assert_array_equal(
        np.load(out), range_image_from_points(cloud, field_of_view=FieldOfView()).image
    )
    run(
        [
            "convert",
            tmp_path / "scan.npy",
            "--out",
            tmp_path / "moved.npy",
            "--sensor-pose",
            "0.24,0,0.4,0,0,0.1",
        ],
        capsys,
    )
    moved = range_image_from_points(cloud, pose=SensorPose(x_m=0.1, yaw_rad=0.1)).image
    np.testing.assert_array_equal(np.load(tmp_path / "moved.npy"), moved)


def test_predict_a_depth_image(tmp_path, capsys):
    """A camera's narrow view: the behaviours whose features read outside it are unknown."""
    depth = np.full((240, 320), 2.5, np.float32)
    np.save(tmp_path / "depth.npy", depth)
    from PIL import Image

    Image.fromarray(np.full((240, 320), 2500, np.uint16)).save(tmp_path / "depth.png")
    results = [
        json.loads(
            run(
                [
                    "predict",
                    MODEL,
                    tmp_path / name,
                    "--intrinsics",
                    "250,250,159.5,119.5",
                    "--json",
                ],
                capsys,
            )
        )
        for name in ("depth.npy", "depth.png")
    ]
    assert results[0]["behaviours"] == results[1]["behaviours"]
    assert results[0]["kind"] == "depth image" and 0.05 < results[0]["coverage_fraction"] < 0.2
    assert None in [row["afforded"] for row in results[0]["behaviours"]]


# -- bags ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("storage", ["sqlite3", "mcap", "ros1"])
def test_predict_a_bag_streams_one_line_a_message(tmp_path, cloud, expected, storage, capsys):
    bag = write_cloud_bag(tmp_path / "run", [cloud, cloud[: len(cloud) // 2]], storage=storage)
    out = run(["predict", MODEL, bag, "--fov", FULL], capsys)  # no --out: the lines on stdout
    lines = [json.loads(line) for line in out.splitlines()]
    assert [line["stamp_ns"] for line in lines] == [
        1_700_000_000_000_000_000,
        1_700_000_000_100_000_000,
    ]
    assert all(line["topic"] == "/points" and line["frame_id"] == "lidar" for line in lines)
    assert lines[0]["afforded"] == expected[0]
    np.testing.assert_allclose(lines[0]["margin"], expected[1], rtol=1e-9)
    # With --out the lines go to the file, a summary to stdout, a picture per message to --png.
    summary = json.loads(
        run(
            [
                "predict",
                MODEL,
                bag,
                "--fov",
                FULL,
                "--out",
                tmp_path / "p.jsonl",
                "--png",
                tmp_path / "pics",
                "--json",
            ],
            capsys,
        )
    )
    assert summary["n_messages"] == 2 and summary["topic"] == "/points"
    assert [json.loads(line) for line in (tmp_path / "p.jsonl").read_text().splitlines()] == lines
    assert len(list((tmp_path / "pics").glob("*.png"))) == 2


def test_predict_a_bag_of_depth_images_with_its_camera_info(tmp_path, capsys):
    ts = typestore_for("mcap")
    t0 = 1_700_000_000_000_000_000
    depth = np.full((120, 160), 2000, np.uint16)
    bag = write_bag(
        tmp_path / "cam",
        "mcap",
        [
            (
                "/camera/depth/camera_info",
                "sensor_msgs/msg/CameraInfo",
                t0,
                camera_info(ts, 125.0, 125.0, 79.5, 59.5, width=160, height=120),
            ),
            ("/camera/depth/image_rect_raw", IMAGE, t0, depth_image(ts, depth, encoding="16UC1")),
            (
                "/camera/depth/image_rect_raw",
                IMAGE,
                t0 + 1,
                depth_image(ts, depth, encoding="16UC1", stamp_ns=t0 + 1),
            ),
        ],
    )
    lines = [json.loads(line) for line in run(["predict", MODEL, bag], capsys).splitlines()]
    assert len(lines) == 2 and lines[0]["afforded"] == lines[1]["afforded"]
    assert None in lines[0]["afforded"] and 0.03 < lines[0]["coverage"] < 0.2
    run(["convert", bag, "--out", tmp_path / "first.npy"], capsys)
    assert (np.load(tmp_path / "first.npy") < SPEC.max_range_m).any()


def test_a_bag_that_fails_part_way_leaves_nothing(tmp_path, cloud, capsys):
    """Message 1 has integer coordinates: exit 2, one line, no --out file, no --png folder
    (the pictures of message 0 were made beside it and are removed)."""
    ts = typestore_for("sqlite3")
    t0 = 1_700_000_000_000_000_000
    bag = write_bag(
        tmp_path / "bad",
        "sqlite3",
        [
            ("/points", POINTCLOUD2, t0, pointcloud2(ts, cloud, stamp_ns=t0)),
            ("/points", POINTCLOUD2, t0 + 1, pointcloud2(ts, cloud, xyz="i2", stamp_ns=t0 + 1)),
        ],
    )
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = ["predict", MODEL, bag, "--out", tmp_path / "p.jsonl", "--png", tmp_path / "pics"]
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "/points[1]" in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
