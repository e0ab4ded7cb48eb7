"""Every file format of afford, one loader (and writer) per format.

- :mod:`afford.io.range_images`: range images (``.npy``, raw 720 x 720 or down-scaled 360 x 360).
- :mod:`afford.io.datasets`: exploration datasets (a zarr v3 directory; ``open_dataset``).
- :mod:`afford.io.json`: ``json_ready``, the one normaliser of data written as JSON.
- :mod:`afford.io.bags`: ROS 1 and ROS 2 bags (sqlite3, MCAP) through ``rosbags``, message by
  message (``iter_sensor_messages``); :mod:`afford.io.pointcloud2` decodes their
  ``PointCloud2`` clouds and depth ``Image`` messages.

Each loader refuses bad input with one :class:`afford.errors.InputError` naming the field and
the value; each writer writes atomically and never replaces a file unless told to.
"""
