"""``afford live`` as a ROS 2 node, on loopback only: a small publisher in the test plays the
robot, the node runs as its own process, and its answers are those of ``afford predict`` on a
bag of the same messages (KITTI's real clouds; a real depth image with its camera_info, into
a model of its camera fit on random features).

Every participant here is confined to 127.0.0.1 (``CYCLONEDDS_URI``, set before any starts)
in this module's own domain, on topics of this run only. Each node's start (imports, model,
discovery) takes seconds: the module is in the slow tier (tests/conftest.py).
"""

from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))
from _robot import (  # noqa: E402
    REAL,
    Robot,
    as_live,
    bag_raw,
    confine_to_loopback,
    domain_for,
    finish,
    start_node,
    unique,
)

confine_to_loopback()
pytest.importorskip("cyclonedds")

from afford.cli import main  # noqa: E402
from afford.live import messages as m  # noqa: E402

DOMAIN = domain_for(150)
MODEL = Path(__file__).resolve().parents[1] / "fixtures" / "v020" / "model20.npz"
#: The KURT3D's whole field: the clouds' pixels all covered, so that the answers are known.
FULL = "-90,90,-90,90"
KITTI = "/kitti/velo/pointcloud"


def _predicted(bag: Path, folder: Path, *args: str, capsys, model: Path = MODEL) -> list[dict]:
    out = folder / f"{bag.name}.jsonl"
    code = main(["predict", str(model), str(bag), "--out", str(out), *args])
    assert code == 0, capsys.readouterr().err
    return [json.loads(line) for line in out.read_text().splitlines()]


def _without_topic(line: dict) -> dict:
    return {k: v for k, v in line.items() if k != "topic"}


def test_live_answers_kitti_clouds_as_predict_answers_the_bags(tmp_path, capsys):
    topic = unique("velodyne_points")
    robot = Robot(DOMAIN, topic, m.PointCloud2)
    node = start_node(MODEL, topic, DOMAIN, "--fov", FULL, "--max-messages", "3", "--json")
    try:
        robot.wait_for_node()
        # The recorder's own CDR bytes, as a ROS 2 driver put them on the wire.
        raws = bag_raw(REAL / "kitti_hdl64_ros2", KITTI)
        clouds = [m.PointCloud2.deserialize(raw) for raw in raws]
        answers = [robot.answer(cloud) for cloud in clouds]
        code, out, err = finish(node)
        markers = robot.markers()
    finally:
        robot.close()
        if node.poll() is None:
            node.kill()
    assert code == 0, err
    for bag in (REAL / "kitti_hdl64_ros2", REAL / "kitti_hdl64.bag"):
        expected = _predicted(bag, tmp_path, "--fov", FULL, capsys=capsys)
        assert [_without_topic(a) for a in answers] == [_without_topic(e) for e in expected]
    assert all(a["topic"] == topic for a in answers)
    assert sum(v is not None for v in answers[0]["afforded"]) == 7
    # One arrow a behaviour, coloured by the answer, in the cloud's frame.
    assert markers, "no MarkerArray came"
    last = markers[-1].markers
    assert [mk.id for mk in last] == list(range(7))
    assert {mk.header.frame_id for mk in last} == {"velo_link"}
    green = [mk.color.g > 0.5 for mk in last]
    assert green == [bool(v) for v in answers[-1]["afforded"]]
    summary = json.loads(out)
    assert summary["n_answered"] == 3 and summary["stopped"] == "max-messages"
    assert summary["type"] == "sensor_msgs/msg/PointCloud2" and summary["n_skipped"] == 0
    assert 0 < summary["latency_ms"]["median"] < 1000
    assert err.count("ms receive to publish") == 3


def _half_middlebury() -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """The Middlebury depth image at every other pixel (371 x 250, 185 kB: a sample that fits a
    default ~208 kB socket buffer whole, where the kernel's rmem_max is the default) and its
    intrinsics."""
    from afford.io.depth import read_depth_png

    k = json.loads((REAL / "motorcycle_depth.json").read_text())
    depth = np.ascontiguousarray(read_depth_png(REAL / "motorcycle_depth.png")[::2, ::2])
    return depth, tuple(k[name] / 2 for name in ("fx", "fy", "cx", "cy"))


@pytest.fixture(scope="module")
def camera_model(tmp_path_factory) -> Path:
    """A model of that camera, fit on random features (in a second): its answers are known
    wherever the camera sees, which is what comparing them needs."""
    from afford.io.models import save_model
    from afford.learning import AffordanceModel, LearningConfig
    from afford.perception import FeatureConfig, feature_table
    from afford.sensors import read_sensor

    depth, (fx, fy, cx, cy) = _half_middlebury()
    sensor = read_sensor(
        {
            "kind": "depth_camera",
            "pose": [0.22, 0.0, 0.3, 0.0, 0.0, 0.0],
            "width": depth.shape[1],
            "height": depth.shape[0],
            "fx": fx,
            "fy": fy,
            "cx": cx,
            "cy": cy,
            "max_range_m": 8.0,
        }
    )
    config = FeatureConfig(image_shape=sensor.image_shape)
    rng = np.random.default_rng(0)
    X = rng.random((100, feature_table(config).size)).astype(np.float32)
    Y = rng.integers(0, 2, (100, 7)).astype(np.int8)
    learning = LearningConfig(n_relevant=8, C=10.0, n_iterations=50)
    model = AffordanceModel(learning, feature_config=config, scanner=sensor).fit(X, Y)
    angles = [float(a) for a in range(-60, 61, 20)]
    provenance = {"behaviour_names": [f"turn{a:+.0f}" for a in angles], "rotation_deg": angles}
    return save_model(
        model, tmp_path_factory.mktemp("camera") / "camera.npz", provenance=provenance
    )


def test_a_depth_camera_with_its_camera_info_answers_as_predict_on_its_bag(
    camera_model, tmp_path, capsys
):
    """The Middlebury depth image (16UC1) and its intrinsics as CameraInfo, into its camera's
    model; then bad images mid-run are logged once and skipped."""
    from _bag_writers import CAMERA_INFO, IMAGE, camera_info, depth_image, typestore_for, write_bag

    depth, (fx, fy, cx, cy) = _half_middlebury()
    ts = typestore_for("mcap")
    stamps = [1_700_000_000_000_000_000 + i * 100_000_000 for i in range(2)]
    info = camera_info(ts, fx, fy, cx, cy, width=depth.shape[1], height=depth.shape[0])
    images = [depth_image(ts, depth, encoding="16UC1", stamp_ns=s) for s in stamps]
    bag = write_bag(
        tmp_path / "camera",
        "mcap",
        [("/cam/depth/camera_info", CAMERA_INFO, stamps[0], info)]
        + [("/cam/depth/image_rect_raw", IMAGE, s, images[i]) for i, s in enumerate(stamps)],
    )
    expected = _predicted(bag, tmp_path, capsys=capsys, model=camera_model)

    topic = unique("depth/image_rect_raw")
    robot = Robot(DOMAIN, topic, m.Image)
    info_writer = robot.also(topic.rsplit("/", 1)[0] + "/camera_info", m.CameraInfo)
    node = start_node(camera_model, topic, DOMAIN, "--max-messages", "2", "--json")
    try:
        robot.wait_for_node()
        # The camera_info publisher is known to the node: it waits for its first message.
        with_info = [(info_writer, as_live(ts, info, CAMERA_INFO))]
        first = robot.answer(as_live(ts, images[0], IMAGE), before=with_info)
        colour = m.Image(header=m.Header(), height=2, width=2, encoding="rgb8", step=6)
        colour.data = bytes(12)
        for _ in range(2):
            robot.writer.write(colour)
            time.sleep(0.3)
        second = robot.answer(as_live(ts, images[1], IMAGE))
        code, out, err = finish(node)
    finally:
        robot.close()
        if node.poll() is None:
            node.kill()
    assert code == 0, err
    assert [_without_topic(a) for a in (first, second)] == [_without_topic(e) for e in expected]
    assert first["frame_id"] == "camera_depth_optical_frame"
    assert None not in first["afforded"] and first["coverage"] == 1.0, first
    summary = json.loads(out)
    assert summary["n_answered"] == 2 and summary["n_skipped"] == 2, summary
    assert summary["type"] == "sensor_msgs/msg/Image"
    assert err.count("skipping a bad message") == 1 and "rgb8" in err


def _one_line_exit_2(code: int, out: str, err: str) -> str:
    lines = err.strip().splitlines()
    assert code == 2, err
    assert lines[-1].startswith("error: ") and "Traceback" not in err, err
    assert out == ""
    return lines[-1]


def test_a_topic_of_another_type_is_one_line_naming_it():
    topic = unique("points")
    robot = Robot(DOMAIN, topic, m.String)
    node = start_node(MODEL, topic, DOMAIN)
    try:
        code, out, err = finish(node)
    finally:
        robot.close()
    line = _one_line_exit_2(code, out, err)
    assert line == (
        "error: --topic: carries std_msgs/msg/String; afford live reads "
        f"sensor_msgs/msg/PointCloud2 or sensor_msgs/msg/Image (got '{topic}')"
    )


def test_a_malformed_first_cloud_is_one_line_naming_the_topic():
    topic = unique("points")
    robot = Robot(DOMAIN, topic, m.PointCloud2)
    node = start_node(MODEL, topic, DOMAIN)
    try:
        robot.wait_for_node()
        cloud = m.PointCloud2.deserialize(bag_raw(REAL / "kitti_hdl64_ros2", KITTI)[0])
        cloud.fields[0].datatype = 3  # x as INT16
        deadline = time.monotonic() + 20
        while node.poll() is None and time.monotonic() < deadline:
            robot.writer.write(cloud)
            time.sleep(0.2)
        code, out, err = finish(node)
    finally:
        robot.close()
    line = _one_line_exit_2(code, out, err)
    assert f"{topic}[0].fields['x'].datatype" in line and "INT16" in line, line


@pytest.mark.parametrize("started", ["in the foreground", "in a background job"])
def test_ctrl_c_stops_the_node_cleanly_with_its_summary(started):
    """Ctrl-C stops the node; also one started where SIGINT is ignored (a non-interactive
    shell's ``afford live ... &``, or a test runner itself run with ``&``), which Python alone
    would leave deaf to it: the node was once found asleep 30 s after the signal that way."""
    topic = unique("points")
    node = start_node(
        MODEL, topic, DOMAIN, "--json", sigint_ignored=started == "in a background job"
    )
    # Until it is waiting for a publisher (it has joined the domain).
    deadline = time.monotonic() + 60
    log = ""
    while "waiting for a publisher" not in log and time.monotonic() < deadline:
        log += node.stderr.readline()
    node.send_signal(signal.SIGINT)
    code, out, err = finish(node, timeout_s=30)
    assert code == 0, log + err
    summary = json.loads(out)
    assert summary["stopped"] == "interrupted" and summary["n_answered"] == 0
    assert "Traceback" not in err


def test_no_return_in_a_cloud_is_every_behaviour_unknown_not_an_error():
    """A cloud of points all behind the sensor (a blinded frame): answered, all unknown."""
    from afford.live.samples import pointcloud2

    topic = unique("points")
    robot = Robot(DOMAIN, topic, m.PointCloud2)
    node = start_node(MODEL, topic, DOMAIN, "--max-messages", "2", "--json")
    try:
        robot.wait_for_node()
        good = m.PointCloud2.deserialize(bag_raw(REAL / "kitti_hdl64_ros2", KITTI)[0])
        behind = pointcloud2(np.tile([-3.0, 0.0, 0.0], (100, 1)), stamp_ns=7, frame_id="lidar")
        answers = [robot.answer(good), robot.answer(behind)]
        code, out, err = finish(node)
    finally:
        robot.close()
    assert code == 0, err
    assert answers[1]["afforded"] == [None] * 7 and answers[1]["stamp_ns"] == 7
