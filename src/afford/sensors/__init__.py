"""The robot's sensor as a swappable part: the paper's KURT3D scanner, a lidar, a depth camera.

``read_sensor(name_or_path)`` gives a frozen, validated sensor (:mod:`afford.sensors.spec`)
from a preset's name (:mod:`afford.sensors.presets`) or a JSON file; :mod:`afford.sensors.
projection` holds its rays and the projection of real points into its image, which the
simulator and real-data input both use. NumPy and numba only: no simulator needed.

Real data into the model's image (the files are :mod:`afford.io`'s):

- :mod:`afford.sensors.frames`: a sensor's pose on the scanner (``SensorPose``) and its field
  of view (``FieldOfView``, ``fov_mask``, ``inferred_fov``);
- :mod:`afford.sensors.clouds`: points and REP-117 rays into the KURT3D's range image, with
  the pixels the sensor covered (``range_image_from_points``, ``range_image_from_rays``,
  ``ProjectedImage``);
- :mod:`afford.sensors.depth`: REP-118 depth images with pinhole ``Intrinsics``
  (``range_image_from_depth``);
- :mod:`afford.sensors.sensor_images`: a cloud or depth image into a lidar's or camera's own
  image (``sensor_image_from_points``, ``sensor_image_from_depth``).
"""

from afford.sensors.clouds import ProjectedImage, range_image_from_points, range_image_from_rays
from afford.sensors.depth import Intrinsics, range_image_from_depth
from afford.sensors.frames import FieldOfView, SensorPose
from afford.sensors.presets import PRESET_NOTES, PRESETS, preset_names, read_sensor
from afford.sensors.projection import (
    SensorImage,
    beam_elevations_deg,
    body_directions,
    column_azimuths_deg,
    feature_directions,
    mount_rotation,
    project_points,
    rpy_rotation,
    sensor_directions,
)
from afford.sensors.sensor_images import sensor_image_from_depth, sensor_image_from_points
from afford.sensors.spec import (
    SENSOR_KINDS,
    DepthCameraSpec,
    LidarSpec,
    Sensor,
    is_sensor,
    sensor_from_dict,
    sensor_kind,
    sensor_to_dict,
)

__all__ = [
    "PRESETS",
    "PRESET_NOTES",
    "preset_names",
    "read_sensor",
    "SensorImage",
    "beam_elevations_deg",
    "body_directions",
    "column_azimuths_deg",
    "feature_directions",
    "mount_rotation",
    "project_points",
    "rpy_rotation",
    "sensor_directions",
    "SENSOR_KINDS",
    "DepthCameraSpec",
    "LidarSpec",
    "Sensor",
    "is_sensor",
    "sensor_from_dict",
    "sensor_kind",
    "sensor_to_dict",
    "FieldOfView",
    "SensorPose",
    "ProjectedImage",
    "range_image_from_points",
    "range_image_from_rays",
    "Intrinsics",
    "range_image_from_depth",
    "sensor_image_from_points",
    "sensor_image_from_depth",
]
