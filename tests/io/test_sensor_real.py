"""Models learned for a sensor answer on its real data (tests/data/README.md has the files).

At test scale (a few dozen simple episodes): what is checked is that the model reads the real
data in its own sensor's image (answers instead of "unknown", the same from a ROS 1 and a ROS 2
bag), and that a cloud of a known scene computed independently of the simulator's rays gives
the simulated scan's predictions.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from afford.cli import main
from afford.io.models import read_model
from afford.sensors import read_sensor
from afford.sensors.sensor_images import sensor_image_from_points

REAL = Path(__file__).resolve().parents[1] / "data" / "real"
EPISODES = 48


def _cli(argv, capsys):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return captured.out


def _learned(tmp: Path, sensor: str, episodes: int = EPISODES) -> Path:
    from afford.commands.data import explore_command

    explore_command(
        sampler="simple", episodes=episodes, out=tmp / "data.zarr", seed=0, sensor=sensor
    )
    assert main(["learn", str(tmp / "data.zarr"), "--out", str(tmp / "model")]) == 0
    return tmp / "model"


@pytest.fixture(scope="module")
def hdl64_model(tmp_path_factory):
    return _learned(tmp_path_factory.mktemp("hdl64"), "hdl64")


@pytest.fixture(scope="module")
def camera_json(tmp_path_factory):
    """The Middlebury camera's intrinsics at a quarter of its size, on the robot's front."""
    k = json.loads((REAL / "motorcycle_depth.json").read_text())
    spec = {
        "kind": "depth_camera",
        "pose": [0.22, 0.0, 0.3, 0.0, 0.0, 0.0],
        "width": k["width"] // 4,
        "height": k["height"] // 4,
        "fx": k["fx"] / 4,
        "fy": k["fy"] / 4,
        "cx": (k["cx"] + 0.5) / 4 - 0.5,
        "cy": (k["cy"] + 0.5) / 4 - 0.5,
        "max_range_m": 8.0,
    }
    path = tmp_path_factory.mktemp("camera") / "motorcycle_camera.json"
    path.write_text(json.dumps(spec))
    return path


def test_the_model_records_its_sensor(hdl64_model):
    saved = read_model(hdl64_model)
    assert saved.model.perception_configs()[1] == read_sensor("hdl64")
    assert saved.model.perception_configs()[0].image_shape == (64, 512)


def test_a_real_kitti_frame_answers_alike_from_ros1_and_ros2_bags(hdl64_model, tmp_path, capsys):
    lines = {}
    for name, bag in (("ros1", REAL / "kitti_hdl64.bag"), ("ros2", REAL / "kitti_hdl64_ros2")):
        out = tmp_path / f"{name}.jsonl"
        _cli(["predict", hdl64_model, bag, "--out", out], capsys)
        lines[name] = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(lines["ros1"]) == 3
    for message in lines["ros1"]:
        answered = sum(a is not None for a in message["afforded"])
        assert answered >= 6, message
        assert message["coverage"] > 0.9
    assert [m["afforded"] for m in lines["ros1"]] == [m["afforded"] for m in lines["ros2"]]
    assert [m["margin"] for m in lines["ros1"]] == [m["margin"] for m in lines["ros2"]]


def test_a_real_depth_image_answers_go_forward(camera_json, tmp_path, capsys):
    model = _learned(tmp_path, str(camera_json), episodes=32)
    capsys.readouterr()  # learn's table
    k = json.loads((REAL / "motorcycle_depth.json").read_text())
    out = _cli(
        [
            "predict",
            model,
            REAL / "motorcycle_depth.png",
            "--intrinsics",
            f"{k['fx']},{k['fy']},{k['cx']},{k['cy']}",
            "--json",
        ],
        capsys,
    )
    result = json.loads(out)
    forward = [b for b in result["behaviours"] if b["rotation_deg"] == 0][0]
    assert forward["afforded"] is not None
    assert result["n_invalid"] == int((np.asarray(_png(REAL / "motorcycle_depth.png")) == 0).sum())


def _png(path):
    from afford.io.depth import read_depth_png

    return read_depth_png(path)


def _box_faces(center, size, step):
    """Points on the five visible faces of an upright box (floor face left out), world frame."""
    (cx, cy), (sx, sy, sz) = center, size
    xs = np.arange(cx - sx / 2, cx + sx / 2 + 1e-9, step)
    ys = np.arange(cy - sy / 2, cy + sy / 2 + 1e-9, step)
    zs = np.arange(0.0, sz + 1e-9, step)
    faces = []
    for x in (cx - sx / 2, cx + sx / 2):
        y, z = np.meshgrid(ys, zs)
        faces.append(np.stack([np.full(y.size, x), y.ravel(), z.ravel()], 1))
    for y in (cy - sy / 2, cy + sy / 2):
        x, z = np.meshgrid(xs, zs)
        faces.append(np.stack([x.ravel(), np.full(x.size, y), z.ravel()], 1))
    x, y = np.meshgrid(xs, ys)
    faces.append(np.stack([x.ravel(), y.ravel(), np.full(x.size, sz)], 1))
    return np.concatenate(faces)


def test_an_independent_cloud_of_a_known_scene_predicts_as_the_simulated_scan(hdl64_model):
    """A tall box ahead on the floor: its faces and the floor sampled densely in the world (no
    ray of the simulator's), put into the sensor's frame by the robot's pose; the nearest
    point of each pixel is the surface the ray would meet."""
    from afford.sim.objects import Box
    from afford.sim.scene import Scene
    from afford.sim.sensor_rays import scan_sensor, sensor_frame
    from afford.sim.world import World

    sensor = read_sensor("hdl64")
    box = {"center": (1.5, 0.2), "size": (0.4, 0.8, 1.6)}
    world = World(Scene(objects=(Box(center=box["center"], size=box["size"]),)))
    world.settle()
    model = read_model(hdl64_model).model
    simulated = model.predict_image(scan_sensor(world, sensor, np.random.default_rng(0)))

    origin, _ = sensor_frame(world, sensor)
    body_rot = world.data.xmat[world.robot_body].reshape(3, 3)
    # The floor in polar steps fine enough for every beam and column (range x 0.1 deg).
    r = origin[2] * np.exp(np.arange(0.0, np.log(sensor.max_range_m * 1.2 / origin[2]), 0.0015))
    theta = np.deg2rad(np.arange(-100.0, 100.0, 0.08))
    rr, tt = np.meshgrid(r, theta)
    floor = np.stack([origin[0] + rr * np.cos(tt), origin[1] + rr * np.sin(tt), 0 * rr], -1)
    world_points = np.concatenate(
        [floor.reshape(-1, 3), _box_faces(box["center"], box["size"], 0.004)]
    )
    cloud = (world_points - origin) @ body_rot  # world -> the sensor's (level-mounted) frame
    projected = sensor_image_from_points(cloud, sensor)
    independent = model.predict_image(projected.image, coverage=projected.coverage)
    assert projected.coverage.all()
    assert int(np.sum(np.asarray(independent) == np.asarray(simulated))) >= 6


def test_explore_and_scan_refuse_a_bad_sensor_in_one_line(tmp_path, capsys):
    out = tmp_path / "data.zarr"
    code = main(
        [
            "explore",
            "--sampler",
            "simple",
            "--episodes",
            "2",
            "--out",
            str(out),
            "--sensor",
            "hdl65",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and "--sensor" in err and "hdl65" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    inside = tmp_path / "inside.json"
    inside.write_text(json.dumps({"preset": "vlp16", "pose": [0, 0, 0.15, 0, 0, 0]}))
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"objects": []}))
    code = main(["scan", str(scene), "--out", str(tmp_path / "x.npy"), "--sensor", str(inside)])
    err = capsys.readouterr().err
    assert code == 2 and "inside the robot's chassis" in err
    assert not (tmp_path / "x.npy").exists()


def test_scan_with_a_sensor_writes_its_own_image(tmp_path, capsys):
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"objects": []}))
    out = _cli(["scan", scene, "--out", tmp_path / "s.npy", "--sensor", "vlp16", "--json"], capsys)
    result = json.loads(out)
    assert result["shape"] == [16, 450] and result["scanner"]["kind"] == "lidar"
    assert np.load(tmp_path / "s.npy").shape == (16, 450)


def _fails(argv, capsys, *words):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    for word in words:
        assert word in err, err


def test_mismatches_are_refused_naming_the_flag(hdl64_model, tmp_path, capsys):
    bag = REAL / "kitti_hdl64.bag"
    _fails(
        ["convert", bag, "--out", tmp_path / "x.npy", "--model", hdl64_model, "--sensor", "vlp16"],
        capsys,
        "--sensor",
        "vlp16",
    )
    _fails(["predict", hdl64_model, REAL / "motorcycle_depth.png"], capsys, "--intrinsics", "lidar")
    kurt = tmp_path / "kurt.npy"
    np.save(kurt, np.full((360, 360), 3.0, dtype=np.float32))
    _fails(["predict", hdl64_model, kurt], capsys, "(64, 512)")
    assert not (tmp_path / "x.npy").exists()


def test_convert_writes_the_models_own_image(hdl64_model, tmp_path, capsys):
    out = tmp_path / "k.npy"
    result = json.loads(
        _cli(
            ["convert", REAL / "kitti_hdl64.bag", "--out", out, "--model", hdl64_model, "--json"],
            capsys,
        )
    )
    image = np.load(out)
    assert image.shape == (64, 512) and result["coverage_fraction"] == 1.0
    # The front half of an all-round frame: about half its points lie behind, outside.
    assert 0.4 < result["n_outside"] / result["n_points"] < 0.6
    # The road ahead: beam r meets it near 1.73 m / tan(-elevation_r) (KITTI's lidar is 1.73 m
    # up; its real beams sit a little off the data sheet's, so within 20 %).
    from afford.sensors import beam_elevations_deg

    elevations = beam_elevations_deg(read_sensor("hdl64"))
    checked = 0
    for row in range(40, 51):
        ahead = image[row, 200:312]
        ahead = ahead[ahead < 20]
        if ahead.size >= 10:
            road = 1.73 / np.tan(np.deg2rad(-elevations[row]))
            assert np.median(ahead) == pytest.approx(road, rel=0.2), row
            checked += 1
    assert checked >= 5


def test_sensor_pose_moves_the_data_into_the_models_frame(hdl64_model):
    """Data from a lidar mounted 0.5 m lower, told so by --sensor-pose, lands where the model's
    own lidar would have seen it."""
    from afford.commands.sensors import parse_sensor_pose

    sensor = read_sensor("hdl64")
    pose = parse_sensor_pose("0,0,1.23,0,0,0", None, sensor)
    assert (pose.x_m, pose.y_m, pose.z_m) == pytest.approx((0.0, 0.0, -0.5))
    el = np.deg2rad(-10.0)
    seen_low = np.array([[5 * np.cos(el), 0.0, 5 * np.sin(el) + 0.5]])  # from 0.5 m lower
    image = sensor_image_from_points(seen_low, sensor, pose=pose).image
    own = sensor_image_from_points(np.array([[5 * np.cos(el), 0.0, 5 * np.sin(el)]]), sensor).image
    np.testing.assert_allclose(image, own, atol=1e-5)
