"""Frame conventions and the transforms between them.

camera optical (x right, y down, z forward) -> base (REP 103: x forward, y left, z up)
-> world/map (x, y on the floor, z up, yaw CCW). All transforms are 4x4 homogeneous
matrices named `<to>_from_<from>`, so products read right to left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nava3_bt.drivers.base import Pose2D
from nava3_bt.drivers.camera import CameraIntrinsics

# Columns are the optical axes expressed in the base frame for a level, forward camera:
# x_c -> -y_b, y_c -> -z_b, z_c -> +x_b.
BASE_FROM_OPTICAL_LEVEL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class CameraMount:
    """Where the camera sits on the base. Positive pitch tilts the view down."""

    x: float = 0.0
    y: float = 0.0
    height: float = 1.0
    pitch_deg: float = 0.0
    yaw_deg: float = 0.0

    def base_from_camera(self) -> np.ndarray:
        pitch, yaw = math.radians(self.pitch_deg), math.radians(self.yaw_deg)
        cp, sp = math.cos(pitch), math.sin(pitch)
        # Rotation about the base y axis by +pitch turns the forward axis toward -z (down).
        rot_pitch = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        cy, sy = math.cos(yaw), math.sin(yaw)
        rot_yaw = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        transform = np.eye(4)
        transform[:3, :3] = rot_yaw @ rot_pitch @ BASE_FROM_OPTICAL_LEVEL
        transform[:3, 3] = (self.x, self.y, self.height)
        return transform


def world_from_base(pose: Pose2D) -> np.ndarray:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    transform = np.eye(4)
    transform[:2, :2] = ((c, -s), (s, c))
    transform[:2, 3] = (pose.x, pose.y)
    return transform


def backproject(u: float, v: float, depth: float, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Pixel (u, v) with planar depth -> point in the camera optical frame (the paper's eq.)."""
    return np.array(
        [
            (u - intrinsics.cx) * depth / intrinsics.fx,
            (v - intrinsics.cy) * depth / intrinsics.fy,
            depth,
        ]
    )


def transform_points(transform: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to an (N, 3) or (3,) array of points."""
    pts = np.asarray(points, dtype=float)
    return pts @ transform[:3, :3].T + transform[:3, 3]
