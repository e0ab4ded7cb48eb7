"""ROS 2's messages as Cyclone DDS types: the sensor data ``afford live`` reads and what it
publishes, declared so that a ROS 2 node (Humble, Jazzy) reads and writes the same bytes.

Each message is a ``cyclonedds.idl.IdlStruct`` dataclass with ROS 2's DDS type name
(``sensor_msgs/msg/PointCloud2`` is ``sensor_msgs::msg::dds_::PointCloud2_``), ``@final``
extensibility (ROS 2's types are final) and ROS 2's fields in ROS 2's order with ROS 2's IDL
types (``uint32``, ``bool``, ``float64[9]``, ...): the plain CDR that ``rmw_cyclonedds`` and
``rmw_fastrtps`` put on the wire is then exactly what these serialise, and the XTypes type
object Cyclone announces is ROS 2's. ``tests/live/test_messages.py`` checks every field against
the Humble and Jazzy message definitions that ``rosbags`` holds and the bytes against
``rosbags``' own CDR serialiser.

The ``uint8[] data`` of a cloud or image is declared ``sequence<uint8>`` (its type object is
ROS 2's) but (de)serialised as one block of bytes: Cyclone's Python binding would otherwise pack
and unpack the 1.4 MB of a 120,000-point cloud value by value (~100 ms and a list of 1.4 million
ints; ~1 ms this way). The bytes on the wire are the same (a 4-byte aligned length, then the
bytes): :func:`_as_byte_block` swaps the member's coder, checked by the tests against the stock
coder's output.

Importing this module imports ``cyclonedds``; :mod:`afford.live` imports it only when a node
starts, so that afford imports without it.
"""

# No ``from __future__ import annotations``: Cyclone reads the fields' types from the
# evaluated annotations (a string such as "sequence[PointField]" it cannot resolve).
from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl._machinery import BytesMachine
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, float32, float64, int32, sequence, uint8, uint32

__all__ = [
    "Time",
    "Duration",
    "Header",
    "PointField",
    "PointCloud2",
    "Image",
    "RegionOfInterest",
    "CameraInfo",
    "String",
    "ColorRGBA",
    "Point",
    "Quaternion",
    "Pose",
    "Vector3",
    "CompressedImage",
    "UVCoordinate",
    "MeshFile",
    "Marker",
    "MarkerArray",
    "ROS_TYPES",
]


def _as_byte_block(cls: type, name: str) -> type:
    """``cls`` with its ``sequence<uint8>`` member ``name`` coded as one block of bytes.

    The struct's coders are built now (Cyclone builds them on first use) and the member's is
    replaced by Cyclone's own ``bytes`` coder, whose encoding of a ``sequence<uint8>`` is the
    same; the member's declared type, and so the announced type object, stays ROS 2's.
    """
    idl = cls.__idl__
    idl.populate()
    for machine in (idl.v1_machine, idl.v2_machine):
        machine.members_machines[name] = BytesMachine()
    return cls


@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    """``builtin_interfaces/msg/Time``."""

    sec: int32 = 0
    nanosec: uint32 = 0


@final
@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    """``builtin_interfaces/msg/Duration``."""

    sec: int32 = 0
    nanosec: uint32 = 0


@final
@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    """``std_msgs/msg/Header`` (ROS 2's: no ``seq``)."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@final
@dataclass
class PointField(IdlStruct, typename="sensor_msgs::msg::dds_::PointField_"):
    """``sensor_msgs/msg/PointField``."""

    name: str = ""
    offset: uint32 = 0
    datatype: uint8 = 0
    count: uint32 = 0


@final
@dataclass
class PointCloud2(IdlStruct, typename="sensor_msgs::msg::dds_::PointCloud2_"):
    """``sensor_msgs/msg/PointCloud2`` (``data``: bytes)."""

    header: Header = field(default_factory=Header)
    height: uint32 = 0
    width: uint32 = 0
    fields: sequence[PointField] = field(default_factory=list)
    is_bigendian: bool = False
    point_step: uint32 = 0
    row_step: uint32 = 0
    data: sequence[uint8] = b""
    is_dense: bool = False


@final
@dataclass
class Image(IdlStruct, typename="sensor_msgs::msg::dds_::Image_"):
    """``sensor_msgs/msg/Image`` (``data``: bytes)."""

    header: Header = field(default_factory=Header)
    height: uint32 = 0
    width: uint32 = 0
    encoding: str = ""
    is_bigendian: uint8 = 0
    step: uint32 = 0
    data: sequence[uint8] = b""


@final
@dataclass
class RegionOfInterest(IdlStruct, typename="sensor_msgs::msg::dds_::RegionOfInterest_"):
    """``sensor_msgs/msg/RegionOfInterest``."""

    x_offset: uint32 = 0
    y_offset: uint32 = 0
    height: uint32 = 0
    width: uint32 = 0
    do_rectify: bool = False


@final
@dataclass
class CameraInfo(IdlStruct, typename="sensor_msgs::msg::dds_::CameraInfo_"):
    """``sensor_msgs/msg/CameraInfo``."""

    header: Header = field(default_factory=Header)
    height: uint32 = 0
    width: uint32 = 0
    distortion_model: str = ""
    d: sequence[float64] = field(default_factory=list)
    k: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)
    r: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)
    p: array[float64, 12] = field(default_factory=lambda: [0.0] * 12)
    binning_x: uint32 = 0
    binning_y: uint32 = 0
    roi: RegionOfInterest = field(default_factory=RegionOfInterest)


@final
@dataclass
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """``std_msgs/msg/String``."""

    data: str = ""


@final
@dataclass
class ColorRGBA(IdlStruct, typename="std_msgs::msg::dds_::ColorRGBA_"):
    """``std_msgs/msg/ColorRGBA``."""

    r: float32 = 0.0
    g: float32 = 0.0
    b: float32 = 0.0
    a: float32 = 0.0


@final
@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    """``geometry_msgs/msg/Point``."""

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    """``geometry_msgs/msg/Quaternion`` (the identity by default, as ROS 2's)."""

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@final
@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    """``geometry_msgs/msg/Pose``."""

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@final
@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    """``geometry_msgs/msg/Vector3``."""

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class CompressedImage(IdlStruct, typename="sensor_msgs::msg::dds_::CompressedImage_"):
    """``sensor_msgs/msg/CompressedImage`` (a Marker's texture)."""

    header: Header = field(default_factory=Header)
    format: str = ""
    data: sequence[uint8] = b""


@final
@dataclass
class UVCoordinate(IdlStruct, typename="visualization_msgs::msg::dds_::UVCoordinate_"):
    """``visualization_msgs/msg/UVCoordinate``."""

    u: float32 = 0.0
    v: float32 = 0.0


@final
@dataclass
class MeshFile(IdlStruct, typename="visualization_msgs::msg::dds_::MeshFile_"):
    """``visualization_msgs/msg/MeshFile``."""

    filename: str = ""
    data: sequence[uint8] = b""


@final
@dataclass
class Marker(IdlStruct, typename="visualization_msgs::msg::dds_::Marker_"):
    """``visualization_msgs/msg/Marker`` (Humble's and Jazzy's: with the texture and mesh
    fields)."""

    header: Header = field(default_factory=Header)
    ns: str = ""
    id: int32 = 0
    type: int32 = 0
    action: int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: Duration = field(default_factory=Duration)
    frame_locked: bool = False
    points: sequence[Point] = field(default_factory=list)
    colors: sequence[ColorRGBA] = field(default_factory=list)
    texture_resource: str = ""
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: sequence[UVCoordinate] = field(default_factory=list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


@final
@dataclass
class MarkerArray(IdlStruct, typename="visualization_msgs::msg::dds_::MarkerArray_"):
    """``visualization_msgs/msg/MarkerArray``."""

    markers: sequence[Marker] = field(default_factory=list)


for _cls in (PointCloud2, Image, CompressedImage, MeshFile):
    _as_byte_block(_cls, "data")

#: ROS 2's name of each type (``sensor_msgs/msg/PointCloud2``) -> its class.
ROS_TYPES: dict[str, type] = {
    "/".join(cls.__idl_typename__.replace("::dds_::", "::").split("::")).rstrip("_"): cls
    for cls in (
        Time,
        Duration,
        Header,
        PointField,
        PointCloud2,
        Image,
        RegionOfInterest,
        CameraInfo,
        String,
        ColorRGBA,
        Point,
        Quaternion,
        Pose,
        Vector3,
        CompressedImage,
        UVCoordinate,
        MeshFile,
        Marker,
        MarkerArray,
    )
}
