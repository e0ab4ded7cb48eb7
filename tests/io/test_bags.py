"""ROS bags and their sensor messages: every layout decoded to the points written, every bad
input one line.

Bags are written here with ``rosbags``' own writers (ROS 2 sqlite3 and MCAP, version 9; ROS 1
with Noetic's types) through ``_bag_writers``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import types

import numpy as np
import pytest
from _bag_writers import (
    CAMERA_INFO,
    IMAGE,
    POINTCLOUD2,
    STORAGES,
    camera_info,
    depth_image,
    pointcloud2,
    storage_file,
    typestore_for,
    write_bag,
    write_cloud_bag,
)

from afford.errors import InputError
from afford.io.bags import (
    BagTopic,
    CameraIntrinsics,
    camera_intrinsics,
    count_messages,
    iter_sensor_messages,
    list_topics,
    sensor_topics,
)
from afford.io.pointcloud2 import decode_depth_image, decode_pointcloud2

TS = typestore_for("sqlite3")
RNG = np.random.default_rng(13)


def cloud(n: int = 60) -> np.ndarray:
    return RNG.uniform(-20.0, 20.0, size=(n, 3))


def as_float32(points: np.ndarray) -> np.ndarray:
    return points.astype(np.float32).astype(np.float64)


def one_line(error: pytest.ExceptionInfo) -> str:
    message = str(error.value)
    assert "\n" not in message and "Traceback" not in message
    return message


# --- PointCloud2 layouts ------------------------------------------------------------------


LAYOUTS = {
    "float32 xyz + intensity, padded points and rows": dict(
        extra=(("intensity", "f4", 16),), point_step=32, row_padding=12
    ),
    "float64 xyz": dict(xyz="f8", extra=(("intensity", "f4", 24),)),
    "float32 big endian": dict(big_endian=True),
    "float64 big endian, padded rows": dict(xyz="f8", big_endian=True, row_padding=5),
    "z y x order, unaligned offsets after a ring field": dict(
        offsets=(11, 7, 3), extra=(("ring", "u2", 0),), point_step=17
    ),
    "organised 5 x 12, padded rows": dict(height=5, row_padding=8),
}


@pytest.mark.parametrize("layout", LAYOUTS.values(), ids=LAYOUTS.keys())
def test_pointcloud2_layouts_decode_to_the_points_written(layout):
    points = cloud(60)
    msg = pointcloud2(TS, points, **layout)
    decoded = decode_pointcloud2(msg)
    expected = points if layout.get("xyz") == "f8" else as_float32(points)
    assert decoded.dtype == np.float64 and decoded.shape == (60, 3)
    np.testing.assert_array_equal(decoded, expected)


def test_organised_cloud_drops_non_finite_points_and_keeps_row_major_order():
    points = cloud(4 * 10)
    points[[0, 13, 27], 0] = np.nan
    points[5, 2] = np.inf
    points[39, 1] = -np.inf
    decoded = decode_pointcloud2(pointcloud2(TS, points, height=4, big_endian=True))
    keep = np.isfinite(points).all(axis=1)
    assert decoded.shape == (35, 3)
    np.testing.assert_array_equal(decoded, as_float32(points[keep]))


def test_pointcloud2_data_may_be_bytes_and_decoding_copies():
    points = cloud(8)
    msg = pointcloud2(TS, points)
    from_bytes = types.SimpleNamespace(**{**vars(msg), "data": bytes(msg.data)})
    np.testing.assert_array_equal(decode_pointcloud2(from_bytes), as_float32(points))
    decoded = decode_pointcloud2(msg)
    msg.data[:] = 0
    np.testing.assert_array_equal(decoded, as_float32(points))


BAD_CLOUDS = {
    "no z field": (dict(names=("x", "y", "height")), "fields", "no z"),
    "integer x, y, z": (dict(xyz="i2"), "fields['x'].datatype", "INT16"),
    "uint8 x, y, z": (dict(xyz="u1"), "fields['x'].datatype", "UINT8"),
    "a field past point_step": (dict(offsets=(0, 4, 12), extra=()), "offset", "point_step"),
}


@pytest.mark.parametrize("layout, field, reason", BAD_CLOUDS.values(), ids=BAD_CLOUDS.keys())
def test_bad_cloud_layouts_are_refused_naming_the_message_and_field(layout, field, reason):
    msg = pointcloud2(TS, cloud(6), **layout)
    if "offsets" in layout:
        msg = types.SimpleNamespace(**{**vars(msg), "point_step": 12})
    with pytest.raises(InputError) as error:
        decode_pointcloud2(msg, where="run.bag: /points[3]")
    message = one_line(error)
    assert message.startswith("run.bag: /points[3].") and field in message and reason in message


def test_short_data_bad_row_step_empty_and_non_finite_clouds_are_refused():
    msg = pointcloud2(TS, cloud(6), row_padding=4)
    short = types.SimpleNamespace(**{**vars(msg), "data": msg.data[:-1]})
    with pytest.raises(InputError, match=r"/p\.data: shorter than row_step \* height"):
        decode_pointcloud2(short, where="/p")
    overlapping = types.SimpleNamespace(**{**vars(msg), "row_step": msg.point_step * 6 - 1})
    with pytest.raises(InputError, match=r"/p\.row_step: must be >= width \* point_step"):
        decode_pointcloud2(overlapping, where="/p")
    empty = pointcloud2(TS, np.zeros((0, 3)))
    with pytest.raises(InputError, match="/p: the point cloud is empty"):
        decode_pointcloud2(empty, where="/p")
    holes = np.full((6, 3), np.nan)
    holes[:, 1] = 1.0
    with pytest.raises(InputError, match="/p: no point has finite x, y and z"):
        decode_pointcloud2(pointcloud2(TS, holes, height=2), where="/p")


# --- depth images -------------------------------------------------------------------------


@pytest.mark.parametrize("big_endian", [False, True])
def test_depth_images_32fc1_and_16uc1_with_padded_rows(big_endian):
    metres = RNG.uniform(0.3, 8.0, size=(7, 9)).astype(np.float32)
    metres[2, 3] = np.nan
    metres[4, 0] = np.inf
    millimetres = RNG.integers(0, 10_000, size=(7, 9)).astype(np.uint16)
    millimetres[0, :3] = 0
    for stored, encoding in ((metres, "32FC1"), (millimetres, "16UC1")):
        msg = depth_image(TS, stored, encoding=encoding, big_endian=big_endian, row_padding=6)
        assert msg.step == 9 * stored.itemsize + 6
        depth, got = decode_depth_image(msg)
        assert got == encoding and depth.dtype == stored.dtype.newbyteorder("=")
        assert depth.flags.c_contiguous and depth.shape == (7, 9)
        np.testing.assert_array_equal(depth, stored)


def test_bad_depth_images_are_refused_naming_the_encoding_or_field():
    colour = depth_image(TS, np.zeros((2, 6), np.uint8), encoding="rgb8")
    with pytest.raises(InputError) as error:
        decode_depth_image(colour, where="/camera/color[0]")
    assert "/camera/color[0].encoding" in one_line(error) and "'rgb8'" in str(error.value)
    msg = depth_image(TS, np.ones((3, 4), np.uint16), row_padding=2)
    short = types.SimpleNamespace(**{**vars(msg), "data": msg.data[:-1]})
    with pytest.raises(InputError, match=r"/d\.data: shorter than step \* height"):
        decode_depth_image(short, where="/d")
    narrow = types.SimpleNamespace(**{**vars(msg), "step": 7})
    with pytest.raises(InputError, match=r"/d\.step: must be >= width \* 2"):
        decode_depth_image(narrow, where="/d")


# --- bags ---------------------------------------------------------------------------------


def sensor_bag(path, storage):
    """/points (3 clouds, the second with a zero header stamp), /depth (2 x 16UC1),
    /camera/color (rgb8) and /chatter (String)."""
    ts = typestore_for(storage)
    clouds = [cloud(50), cloud(70), cloud(40)]
    clouds[1][:5] = np.nan
    t0 = 1_700_000_000_000_000_000
    messages = []
    for k, points in enumerate(clouds):
        stamp = 0 if k == 1 else t0 + k * 100_000_000 - 7
        msg = pointcloud2(ts, points, height=10 if k == 1 else 1, stamp_ns=stamp, frame_id="os")
        messages.append(("/points", POINTCLOUD2, t0 + k * 100_000_000, msg))
    for k in range(2):
        depth = np.full((4, 5), 1500 + k, np.uint16)
        messages.append(("/depth", IMAGE, t0 + k, depth_image(ts, depth, row_padding=2)))
    colour = depth_image(ts, np.zeros((4, 15), np.uint8), encoding="rgb8")
    messages.append(("/camera/color", IMAGE, t0 + 3, colour))
    chatter = ts.types["std_msgs/msg/String"](data="hello")
    messages.append(("/chatter", "std_msgs/msg/String", t0 + 4, chatter))
    messages.sort(key=lambda m: m[2])
    return write_bag(path, storage, messages), clouds, t0


@pytest.mark.parametrize("storage", STORAGES)
def test_bag_round_trip_topics_counts_stamps_and_points(tmp_path, storage):
    bag, clouds, t0 = sensor_bag(tmp_path / "run", storage)
    assert list_topics(bag) == [
        BagTopic("/camera/color", IMAGE, 1),
        BagTopic("/chatter", "std_msgs/msg/String", 1),
        BagTopic("/depth", IMAGE, 2),
        BagTopic("/points", POINTCLOUD2, 3),
    ]
    assert sensor_topics(bag) == [BagTopic("/depth", IMAGE, 2), BagTopic("/points", POINTCLOUD2, 3)]
    assert count_messages(bag, "/points") == 3 and count_messages(bag, "/depth") == 2
    read = list(iter_sensor_messages(bag, topic="/points"))
    assert [m.stamp_ns for m in read] == [t0 - 7, t0 + 100_000_000, t0 + 200_000_000 - 7]
    assert [m.stamp_source for m in read] == ["header", "log", "header"]
    assert [(m.width, m.height) for m in read] == [(50, 1), (7, 10), (40, 1)]
    for message, points in zip(read, clouds, strict=True):
        assert (message.kind, message.msgtype, message.topic) == ("points", POINTCLOUD2, "/points")
        assert message.frame_id == "os" and message.depth is None and message.encoding is None
        np.testing.assert_array_equal(message.points, as_float32(points[np.isfinite(points[:, 0])]))
        assert not message.points.flags.writeable
    depth = list(iter_sensor_messages(bag, topic="/depth"))
    assert [(m.kind, m.encoding, m.points) for m in depth] == [("depth", "16UC1", None)] * 2
    assert depth[1].frame_id == "camera_depth_optical_frame"
    np.testing.assert_array_equal(depth[1].depth, np.full((4, 5), 1501, np.uint16))


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_bare_ros2_storage_file_reads_as_its_folder(tmp_path, storage):
    bag = write_cloud_bag(tmp_path / "run", [cloud(20), cloud(30)], storage=storage)
    bare = storage_file(bag)
    assert bare.suffix == {"sqlite3": ".db3", "mcap": ".mcap"}[storage]
    assert count_messages(bare) == 2
    assert [m.points.shape[0] for m in iter_sensor_messages(bare)] == [20, 30]


@pytest.mark.parametrize(
    "storage, compression",
    [("sqlite3", "message"), ("mcap", "message"), ("sqlite3", "file"), ("ros1", "bz2")],
)
def test_compressed_bags_read_as_plain_ones(tmp_path, storage, compression):
    clouds = [cloud(20), cloud(30)]
    bag = write_cloud_bag(tmp_path / "z", clouds, storage=storage, compression=compression)
    read = [m.points for m in iter_sensor_messages(bag)]
    for points, expected in zip(read, clouds, strict=True):
        np.testing.assert_array_equal(points, as_float32(expected))


@pytest.mark.parametrize("storage", STORAGES)
def test_the_only_sensor_topic_is_the_default(tmp_path, storage):
    bag = write_cloud_bag(tmp_path / "run", [cloud(10)] * 3, storage=storage, topic="/os/points")
    assert count_messages(bag) == 3
    assert [m.topic for m in iter_sensor_messages(bag)] == ["/os/points"] * 3


def test_topic_selection_errors_list_the_sensor_topics(tmp_path):
    bag, _, _ = sensor_bag(tmp_path / "run", "mcap")
    with pytest.raises(InputError) as error:
        iter_sensor_messages(bag)
    message = one_line(error)
    assert message.startswith("topic: not given, and ") and "several sensor topics" in message
    assert "/points (sensor_msgs/msg/PointCloud2, 3 messages)" in message
    assert "/depth (sensor_msgs/msg/Image, 2 messages)" in message
    assert "/camera/color" not in message  # rgb8 is not depth
    with pytest.raises(InputError) as error:
        count_messages(bag, "/lidar")
    message = one_line(error)
    assert message.startswith("topic: is not in ") and "/points (" in message
    assert "(got '/lidar')" in message
    with pytest.raises(InputError, match="topic: carries std_msgs/msg/String, not"):
        iter_sensor_messages(bag, topic="/chatter")
    # A colour image topic named explicitly fails at its first message, naming the encoding.
    with pytest.raises(InputError, match=r"/camera/color\[0\]\.encoding: is not a depth"):
        list(iter_sensor_messages(bag, topic="/camera/color"))


def test_a_bag_without_sensor_topics_lists_its_topics(tmp_path):
    ts = typestore_for("ros1")
    chatter = ts.types["std_msgs/msg/String"](data="x")
    bag = write_bag(tmp_path / "talk", "ros1", [("/chatter", "std_msgs/msg/String", 5, chatter)])
    with pytest.raises(InputError) as error:
        iter_sensor_messages(bag, field="INPUT")
    message = one_line(error)
    assert message.startswith("INPUT: has no PointCloud2 topic or depth Image")
    assert "/chatter (std_msgs/msg/String, 1 message)" in message and "talk.bag" in message


def test_a_bad_message_names_the_file_topic_and_index(tmp_path):
    ts = typestore_for("sqlite3")
    good = pointcloud2(ts, cloud(5))
    bad = pointcloud2(ts, cloud(5), xyz="i4")
    messages = [("/points", POINTCLOUD2, k, m) for k, m in enumerate([good, good, bad])]
    bag = write_bag(tmp_path / "run", "sqlite3", messages)
    stream = iter_sensor_messages(bag)
    assert next(stream).points.shape == (5, 3) and next(stream).points.shape == (5, 3)
    with pytest.raises(InputError) as error:
        next(stream)
    assert one_line(error).startswith(f"{bag}: /points[2].fields['x'].datatype: x is INT32")


@pytest.mark.parametrize("storage", ["ros1", "sqlite3"])
def test_camera_intrinsics_come_from_the_sibling_camera_info_topic(tmp_path, storage):
    ts = typestore_for(storage)
    info = camera_info(ts, 386.5, 385.25, 321.0, 238.75, width=640, height=480)
    uncalibrated = camera_info(ts, 0.0, 0.0, 0.0, 0.0, width=64, height=48)
    depth = depth_image(ts, np.ones((4, 5), np.uint16))
    bag = write_bag(
        tmp_path / "cam",
        storage,
        [
            ("/camera/depth/camera_info", CAMERA_INFO, 1, info),
            ("/camera/depth/image_rect_raw", IMAGE, 2, depth),
            ("/camera/ir/camera_info", CAMERA_INFO, 3, uncalibrated),
            ("/camera/ir/image", IMAGE, 4, depth),
            ("/other/image", IMAGE, 5, depth),
        ],
    )
    assert camera_intrinsics(bag, "/camera/depth/image_rect_raw") == CameraIntrinsics(
        386.5, 385.25, 321.0, 238.75, 640, 480, "/camera/depth/camera_info"
    )
    assert camera_intrinsics(bag, "/other/image") is None
    with pytest.raises(InputError) as error:
        camera_intrinsics(bag, "/camera/ir/image")
    assert "/camera/ir/camera_info[0].K: fx, fy must be > 0" in one_line(error)


# --- broken files -------------------------------------------------------------------------


def read_all(path):
    return [m.stamp_ns for m in iter_sensor_messages(path)]


@pytest.mark.parametrize("storage", STORAGES)
@pytest.mark.parametrize("keep", [0.0, 0.2, 0.6, 0.95])
def test_truncated_bags_are_one_line_naming_the_file(tmp_path, storage, keep):
    bag = write_cloud_bag(tmp_path / "run", [cloud(300) for _ in range(4)], storage=storage)
    data = storage_file(bag)
    with data.open("r+b") as handle:
        handle.truncate(int(data.stat().st_size * keep))
    with pytest.raises(InputError) as error:
        read_all(bag)
    message = one_line(error)
    assert message.startswith("bag: is not a readable ROS bag, or is corrupt (")
    assert message.endswith(f"(got {str(bag)!r})")


@pytest.mark.parametrize("suffix", [".bag", ".db3", ".mcap"])
def test_garbage_files_are_refused(tmp_path, suffix):
    junk = tmp_path / f"junk{suffix}"
    junk.write_bytes(np.random.default_rng(1).bytes(3000))
    with pytest.raises(InputError) as error:
        list_topics(junk)
    assert one_line(error).startswith("bag: is not a readable ROS bag")


def test_a_corrupt_database_part_way_stops_with_one_line(tmp_path):
    bag = write_cloud_bag(tmp_path / "run", [cloud(2000) for _ in range(6)], storage="sqlite3")
    data = storage_file(bag)
    with data.open("r+b") as handle:
        handle.seek(int(data.stat().st_size * 0.7))
        handle.write(np.random.default_rng(2).bytes(4000))
    with pytest.raises(InputError) as error:
        read_all(bag)
    assert one_line(error).startswith("bag: is not a readable ROS bag, or is corrupt")


def test_missing_paths_other_files_and_misnamed_ros1_bags(tmp_path):
    with pytest.raises(InputError, match="bag: does not exist"):
        list_topics(tmp_path / "nothing.bag")
    folder = tmp_path / "folder"
    folder.mkdir()
    with pytest.raises(InputError, match="bag: is not a readable ROS bag"):
        list_topics(folder)
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(InputError, match="Unrecognized storage format"):
        list_topics(text)
    bag = write_cloud_bag(tmp_path / "run", [cloud(5)], storage="ros1")
    renamed = shutil.copy(bag, tmp_path / "run.rosbag")
    with pytest.raises(InputError, match="is a ROS 1 bag: its name must end in .bag"):
        list_topics(renamed)
    metadata = write_cloud_bag(tmp_path / "r2", [cloud(5)], storage="mcap") / "metadata.yaml"
    metadata.write_text("rosbag2_bagfile_information: [\n")
    with pytest.raises(InputError, match="bag: is not a readable ROS bag"):
        list_topics(metadata.parent)


def test_afford_io_imports_without_rosbags_and_says_what_to_install(tmp_path):
    bag = write_cloud_bag(tmp_path / "run", [cloud(5)], storage="mcap")
    code = (
        "import sys\n"
        "sys.modules['rosbags'] = None\n"  # any import of rosbags now fails
        "import afford.io, afford.io.bags, afford.io.pointcloud2\n"
        "from afford.errors import InputError\n"
        "try:\n"
        "    afford.io.bags.list_topics(sys.argv[1])\n"
        "except InputError as error:\n"
        "    print(error)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(bag)], capture_output=True, text=True, check=True
    )
    assert "pip install 'afford[sensors]'" in done.stdout and done.stdout.count("\n") == 1
