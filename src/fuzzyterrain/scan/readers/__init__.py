"""Readers of point-cloud files and ROS bags, and the :func:`read_point_cloud` dispatcher.

Every third-party library is imported inside the reader that needs it; install them all with
``pip install 'fuzzyterrain[io]'``.
"""

from fuzzyterrain.scan.readers.dispatch import BAG_SUFFIXES, CLOUD_SUFFIXES, read_point_cloud
from fuzzyterrain.scan.readers.e57 import read_e57
from fuzzyterrain.scan.readers.las import read_las
from fuzzyterrain.scan.readers.npy import read_npy
from fuzzyterrain.scan.readers.pcd import read_pcd
from fuzzyterrain.scan.readers.ply import read_ply
from fuzzyterrain.scan.readers.pointcloud2 import pointcloud2_xyz
from fuzzyterrain.scan.readers.rosbag import pointcloud2_topics, read_bag
from fuzzyterrain.scan.readers.text import read_text

__all__ = [
    "BAG_SUFFIXES",
    "CLOUD_SUFFIXES",
    "pointcloud2_topics",
    "pointcloud2_xyz",
    "read_bag",
    "read_e57",
    "read_las",
    "read_npy",
    "read_pcd",
    "read_ply",
    "read_point_cloud",
    "read_text",
]
