"""Frame conventions, the values every layer shares (poses, intrinsics) and the transforms.

camera optical (x right, y down, z forward) -> base (REP 103: x forward, y left, z up)
-> world/map (x, y on the floor, z up, yaw CCW). All transforms are 4x4 homogeneous
matrices named `<to>_from_<from>`, so products read right to left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the map/world frame (REP 103: x, y on the floor, yaw CCW, radians)."""

    x: float
    y: float
    yaw: float

    def distance_to(self, other: Pose2D) -> float:
        return math.hypot(other.x - self.x, other.y - self.y)

    def compose(self, local: Pose2D) -> Pose2D:
        """This pose followed by `local`, expressed in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            x=self.x + c * local.x - s * local.y,
            y=self.y + s * local.x + c * local.y,
            yaw=wrap_angle(self.yaw + local.yaw),
        )

    def inverse(self) -> Pose2D:
        """The pose that composed with this one gives the identity."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            -(c * self.x + s * self.y), -(-s * self.x + c * self.y), wrap_angle(-self.yaw)
        )


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics; pixel (u, v) integers are pixel centres, as RealSense uses them."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def d435i_color_640x480(cls) -> CameraIntrinsics:
        """What the authors' D435i colour stream reported at 640x480."""
        return cls(width=640, height=480, fx=606.0, fy=606.0, cx=335.0, cy=239.0)

    def decimated(self, step: int) -> CameraIntrinsics:
        """The intrinsics of every `step`-th pixel (pixel centres stay pixel centres)."""
        return CameraIntrinsics(
            width=len(range(0, self.width, step)),
            height=len(range(0, self.height, step)),
            fx=self.fx / step,
            fy=self.fy / step,
            cx=self.cx / step,
            cy=self.cy / step,
        )

    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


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


def project_to_pixel(point: np.ndarray, intrinsics: CameraIntrinsics) -> tuple[float, float] | None:
    """A point in the camera optical frame -> pixel (u, v); None when it is behind the camera."""
    x, y, z = (float(c) for c in point)
    if z <= 1e-6:
        return None
    return intrinsics.fx * x / z + intrinsics.cx, intrinsics.fy * y / z + intrinsics.cy
