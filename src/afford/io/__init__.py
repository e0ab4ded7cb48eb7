"""Every file format of afford, one loader (and writer) per format.

- :mod:`afford.io.range_images`: range images (``.npy``, raw 720 x 720 or down-scaled 360 x 360).
- :mod:`afford.io.datasets`: exploration datasets (a zarr v3 directory; ``open_dataset``).
- :mod:`afford.io.clouds`, :mod:`afford.io.ply` and :mod:`afford.io.pcd`: point-cloud files
  (.npy, .npz, PLY, PCD); :mod:`afford.io.depth`: 16-bit depth PNGs.
- :mod:`afford.io.bags`: ROS 1 and ROS 2 bags (sqlite3, MCAP) through ``rosbags``, message by
  message (``iter_sensor_messages``); :mod:`afford.io.pointcloud2` decodes their
  ``PointCloud2`` clouds and depth ``Image`` messages.

Each loader refuses bad input with one :class:`afford.errors.InputError` naming the field and
the value; each writer writes atomically and never replaces a file unless told to.

Formats only: what a sensor's data becomes (the model's range image, the pixels it covers, the
frames) is computed in :mod:`afford.sensors` (``clouds``, ``depth``, ``sensor_images``,
``frames``); ``pyproject.toml``'s import-linter contracts keep it out of here.
"""
