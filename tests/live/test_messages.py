"""``afford live``'s parts that open no DDS: the ROS 2 messages (fields against Humble's and
Jazzy's definitions, bytes against ``rosbags``' CDR and a recorder's), ROS 2's names on DDS, the
domain id, the arrows' geometry and colours, and the one line without Cyclone DDS."""

# No ``from __future__ import annotations``: the twin IdlStruct below is read by Cyclone from
# its evaluated annotations.

import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _robot import REAL, bag_raw, confine_to_loopback  # noqa: E402

confine_to_loopback()  # nothing here opens DDS; should anything, it stays on 127.0.0.1

cyclonedds = pytest.importorskip("cyclonedds")

from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl import types as t  # noqa: E402
from cyclonedds.idl.annotations import final  # noqa: E402

from afford.cli import main  # noqa: E402
from afford.errors import InputError  # noqa: E402
from afford.live import messages as m  # noqa: E402
from afford.live import names, samples  # noqa: E402

STORES = ("ROS2_HUMBLE", "ROS2_JAZZY")
BASE = {
    bool: "bool",
    str: "string",
    t.uint8: "uint8",
    t.uint32: "uint32",
    t.int32: "int32",
    t.float32: "float32",
    t.float64: "float64",
}


def _typestore(store: str):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(getattr(Stores, store))


def _ros_name(cls: type) -> str:
    return next(name for name, c in m.ROS_TYPES.items() if c is cls)


def _describe(hint):
    """A field's type as ``rosbags`` describes it: (kind, detail)."""
    meta = getattr(hint, "__metadata__", ())
    if meta and isinstance(meta[0], t.sequence | t.array):
        hint = meta[0]  # Annotated[Sequence[...], sequence[...]]
    if isinstance(hint, t.sequence):
        return ("SEQUENCE", (_describe(hint.subtype), 0))
    if isinstance(hint, t.array):
        return ("ARRAY", (_describe(hint.subtype), hint.length))
    if isinstance(hint, type) and issubclass(hint, IdlStruct):
        return ("NAME", _ros_name(hint))
    return ("BASE", (BASE[hint], 0))


def _rosbags_describe(node):
    kind, detail = node
    if kind.name == "SEQUENCE" or kind.name == "ARRAY":
        return (kind.name, (_rosbags_describe(detail[0]), detail[1]))
    return (kind.name, detail)


@pytest.mark.parametrize("store", STORES)
@pytest.mark.parametrize("ros_name", sorted(m.ROS_TYPES))
def test_every_message_has_ros2s_fields_in_ros2s_order(store, ros_name):
    cls = m.ROS_TYPES[ros_name]
    ours = [(name, _describe(hint)) for name, hint in cls.__annotations__.items()]
    theirs = [
        (name, _rosbags_describe(node)) for name, node in _typestore(store).fielddefs[ros_name][1]
    ]
    assert ours == theirs
    assert cls.__idl_typename__ == names.dds_type(ros_name)
    assert cls.__idl_annotations__.get("extensibility") == "final"


def _cloud(n=1000, seed=0):
    points = np.random.default_rng(seed).normal(size=(n, 3)) + [4.0, 0.0, 0.0]
    return samples.pointcloud2(
        points, stamp_ns=1_700_000_000_123_456_789, frame_id="os_lidar", intensity=np.ones(n)
    )


def _marker_array():
    arrows = np.arange(7 * 6, dtype=float).reshape(7, 2, 3)
    verdicts = [True, False, None, True, True, False, None]
    return samples.behaviour_markers(verdicts, arrows, stamp_ns=5_000_000_007, frame_id="base")


@pytest.mark.parametrize("store", STORES)
def test_the_bytes_are_ros2s_cdr(store):
    """Each message serialised by Cyclone reads back with ``rosbags`` and serialises there to
    the very same bytes."""
    ts = _typestore(store)
    cases = {
        "sensor_msgs/msg/PointCloud2": _cloud(),
        "sensor_msgs/msg/Image": samples.depth_image(
            np.arange(12, dtype=np.uint16).reshape(3, 4), stamp_ns=3, frame_id="cam"
        ),
        "sensor_msgs/msg/CameraInfo": samples.camera_info(
            500.0, 501.0, 319.5, 239.5, width=640, height=480, stamp_ns=4, frame_id="cam"
        ),
        "std_msgs/msg/String": m.String(data='{"afforded": [true]}'),
        "visualization_msgs/msg/MarkerArray": _marker_array(),
    }
    for ros_name, message in cases.items():
        ours = message.serialize()
        theirs = ts.deserialize_cdr(ours, ros_name)
        assert bytes(ts.serialize_cdr(theirs, ros_name)) == ours, ros_name
    read = ts.deserialize_cdr(cases["visualization_msgs/msg/MarkerArray"].serialize(), ros_name)
    assert [marker.id for marker in read.markers] == list(range(7))
    assert read.markers[1].color.r == pytest.approx(0.9) and read.markers[1].points[1].z == 11.0


def test_a_recorded_ros2_cloud_decodes_as_rosbags_reads_it():
    """The CDR bytes a ROS 2 recorder stored (KITTI's MCAP bag) decode to the same cloud."""
    from afford.io.bags import iter_sensor_messages
    from afford.io.pointcloud2 import decode_pointcloud2

    bag = REAL / "kitti_hdl64_ros2"
    raws = bag_raw(bag, "/kitti/velo/pointcloud")
    for raw, expected in zip(raws, iter_sensor_messages(bag), strict=True):
        cloud = m.PointCloud2.deserialize(raw)
        assert samples.stamp_ns_of(cloud) == expected.stamp_ns
        assert cloud.header.frame_id == expected.frame_id
        np.testing.assert_array_equal(decode_pointcloud2(cloud), expected.points)


@final
@dataclass
class StockCloud(IdlStruct, typename="sensor_msgs::msg::dds_::PointCloud2_"):
    """PointCloud2 with Cyclone's own coder of ``data`` (value by value)."""

    header: m.Header = field(default_factory=m.Header)
    height: t.uint32 = 0
    width: t.uint32 = 0
    fields: t.sequence[m.PointField] = field(default_factory=list)
    is_bigendian: bool = False
    point_step: t.uint32 = 0
    row_step: t.uint32 = 0
    data: t.sequence[t.uint8] = field(default_factory=list)
    is_dense: bool = False


def test_the_block_coder_writes_what_cyclones_own_writes_and_announces_the_same_type():
    cloud = _cloud(n=50)
    stock = StockCloud(**{**vars(cloud), "data": list(cloud.data)})
    assert cloud.serialize() == stock.serialize()
    back = m.PointCloud2.deserialize(stock.serialize())
    assert isinstance(back.data, bytes) and back.data == cloud.data
    assert m.PointCloud2.__idl__.get_type_id() == StockCloud.__idl__.get_type_id()


# -- names and the domain -----------------------------------------------------------------------


def test_ros2_names_on_dds():
    assert names.dds_topic("/points") == "rt/points"
    assert names.dds_topic("ouster/points") == "rt/ouster/points"
    assert names.ros_topic("rt/afford/markers") == "/afford/markers"
    assert names.ros_topic("rq/add_two_intsRequest") is None
    assert names.ros_type("sensor_msgs::msg::dds_::PointCloud2_") == "sensor_msgs/msg/PointCloud2"
    assert names.ros_type("Plain") == "Plain"
    beside = names.sibling_topic("/cam/depth/image_rect_raw", "camera_info")
    assert beside == "/cam/depth/camera_info"
    assert names.sibling_topic("/image", "camera_info") == "/camera_info"
    for bad in ("", "/", "//points", "/points/", "/2d/points", "/points x", "/pünkte"):
        with pytest.raises(InputError, match="--topic: is not a ROS 2 topic name"):
            names.dds_topic(bad)


def test_the_domain_is_the_flag_else_ros_domain_id_else_0():
    assert names.domain_id(None, {}) == 0
    assert names.domain_id(None, {"ROS_DOMAIN_ID": " 42 "}) == 42
    assert names.domain_id(7, {"ROS_DOMAIN_ID": "42"}) == 7
    assert names.domain_id(232, {}) == 232
    for value in (-1, 233, 1000):
        with pytest.raises(InputError, match=r"--domain-id: must be an integer 0\.\.232"):
            names.domain_id(value, {})
    for text in ("x", "300"):
        with pytest.raises(InputError, match="ROS_DOMAIN_ID: must be"):
            names.domain_id(None, {"ROS_DOMAIN_ID": text})


def test_the_loopback_configuration_names_only_127_0_0_1():
    config = names.loopback_config()
    assert "127.0.0.1" in config and "<AllowMulticast>false</AllowMulticast>" in config
    import re

    assert set(re.findall(r'address="([^"]+)"', config)) == {"127.0.0.1"}


# -- the arrows ---------------------------------------------------------------------------------


def test_arrows_run_along_each_heading_on_the_floor_in_the_sensors_frame():
    from afford.sensors.frames import SensorPose
    from afford.sensors.headings import heading_arrows
    from afford.sensors.projection import rpy_rotation

    turns = [-60.0, 0.0, 90.0]
    # A level sensor 0.5 m up, 0.1 m ahead of the base origin.
    arrows = heading_arrows(
        turns, mount_rotation=np.eye(3), mount_translation_m=[0.1, 0.0, 0.5], length_m=1.0
    )
    np.testing.assert_allclose(arrows[:, 0], [[-0.1, 0.0, -0.45]] * 3, atol=1e-12)
    np.testing.assert_allclose(arrows[1, 1], [0.9, 0.0, -0.45], atol=1e-12)
    np.testing.assert_allclose(arrows[2, 1], [-0.1, 1.0, -0.45], atol=1e-12)
    np.testing.assert_allclose(arrows[0, 1, :2], [-0.1 + 0.5, -np.sqrt(3) / 2], atol=1e-12)
    # Pitched 30 deg down: the floor ahead lies ahead and below, x grows along the arrow.
    mount = rpy_rotation(0.0, 30.0, 0.0)
    down = heading_arrows([0.0], mount_rotation=mount, mount_translation_m=[0, 0, 0.5])
    back_in_base = down[0] @ mount.T + [0, 0, 0.5]
    np.testing.assert_allclose(back_in_base, [[0, 0, 0.05], [0.7, 0, 0.05]], atol=1e-12)
    # The same through --sensor-pose on a level mount; and a camera's optical frame.
    posed = heading_arrows(
        [0.0],
        mount_rotation=np.eye(3),
        mount_translation_m=[0, 0, 0.5],
        pose=SensorPose(pitch_rad=np.radians(30.0)),
    )
    np.testing.assert_allclose(posed, down, atol=1e-12)
    optical = heading_arrows([0.0], mount_rotation=np.eye(3), mount_translation_m=[0, 0, 0.5])
    camera = heading_arrows(
        [0.0], mount_rotation=np.eye(3), mount_translation_m=[0, 0, 0.5], optical=True
    )
    # Optical: x right (-y), y down (-z), z forward (x).
    np.testing.assert_allclose(camera[0, 1], [0.0, 0.45, 0.7], atol=1e-12)
    np.testing.assert_allclose(optical[0, 1], [0.7, 0.0, -0.45], atol=1e-12)


def test_markers_are_arrows_green_red_grey_by_verdict():
    array = _marker_array()
    assert [marker.type for marker in array.markers] == [samples.ARROW] * 7
    colours = [(mk.color.r, mk.color.g, mk.color.b) for mk in array.markers]
    expected = [True, False, None, True, True, False, None]
    for colour, verdict in zip(colours, expected, strict=True):
        assert colour == pytest.approx(samples.COLOURS[verdict][:3])
    assert array.markers[0].header.frame_id == "base"
    assert samples.stamp_ns_of(array.markers[0]) == 5_000_000_007
    assert array.markers[0].lifetime.sec == 1


# -- without Cyclone DDS ------------------------------------------------------------------------


def test_without_cyclonedds_live_is_one_line_exit_2(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "cyclonedds.domain", None)
    code = main(["live", "general", "--topic", "/points"])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1, err
    assert "needs Cyclone DDS: pip install 'afford[live]'" in err[0]


def test_afford_imports_without_cyclonedds():
    import subprocess

    code = (
        "import sys; sys.modules['cyclonedds'] = None; "
        "import afford.cli, afford.live, afford.live.names, afford.live.node, afford.commands.live"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# -- bad flags: refused before the domain is joined ---------------------------------------------

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "v020" / "model20.npz"
BAD_FLAGS = {
    "domain id": (("--domain-id", "300"), "--domain-id: must be an integer 0..232 (got 300)"),
    "topic": (("--topic", "/2d//points"), "--topic: is not a ROS 2 topic name"),
    "max messages": (("--max-messages", "0"), "--max-messages: must be at least 1 (got 0)"),
    "prefix": (("--prefix", "afford//x"), "--prefix: is not a ROS 2 topic name"),
    "sensor pose": (("--sensor-pose", "1,2"), "--sensor-pose: must be 6 finite numbers"),
    "fov": (("--fov", "0,1"), "--fov: must be 4 finite numbers"),
    "sensor": (("--sensor", "vlp16"), "--sensor: is not the sensor the model was learned with"),
    "model": (("MODEL", "nope.npz"), "MODEL: "),
}


@pytest.mark.parametrize("case", BAD_FLAGS.values(), ids=BAD_FLAGS.keys())
def test_bad_flags_are_one_line_exit_2(case, tmp_path, capsys, monkeypatch):
    (flag, value), needle = case
    args = {"MODEL": str(FIXTURE), "--topic": "/points"}
    args[flag] = str(tmp_path / value) if flag == "MODEL" else value
    argv = ["live", args.pop("MODEL")] + [x for pair in args.items() for x in pair]
    # Nothing may join a domain: a participant made here would fail the test.
    monkeypatch.setattr("afford.live.node.Participant.__init__", _no_domain)
    code = main(argv)
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == 2 and len(lines) == 1, captured.err
    assert lines[0].startswith("error: " + needle), lines[0]
    assert captured.out == ""


def _no_domain(self, domain):
    raise AssertionError("joined a domain")
