"""
Session-wide test set-up.

DDS stays on this machine: the shared-memory-only Fast DDS profile and a ROS_DOMAIN_ID chosen
per test session (DESIGN.md), set before anything imports rclpy.
"""

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]

os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(ROOT / 'config' / 'dds' / 'fastdds_shm_only.xml')
os.environ['RMW_IMPLEMENTATION'] = 'rmw_fastrtps_cpp'
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('MPLBACKEND', 'Agg')
