"""The RGB-D camera seam and the frame it produces."""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

from nava3_bt.drivers.closeable import Closeable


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

    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class RGBDFrame:
    """One aligned RGB-D capture.

    depth is planar z in metres (float32); invalid pixels are NaN. `base_from_camera` is the
    4x4 transform of the camera optical frame (x right, y down, z forward) in the base frame.
    `instance_ids` exists only in simulation (ground-truth instance indices, 0 = nothing).
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: CameraIntrinsics
    base_from_camera: np.ndarray
    timestamp: float
    instance_ids: np.ndarray | None = None

    @property
    def valid_depth(self) -> np.ndarray:
        return np.isfinite(self.depth) & (self.depth > 0.0)


class Camera(Closeable):
    """Abstract RGB-D camera."""

    @property
    @abc.abstractmethod
    def intrinsics(self) -> CameraIntrinsics:
        """Intrinsics of the frames `capture` returns (depth is aligned to colour)."""

    @abc.abstractmethod
    def capture(self) -> RGBDFrame:
        """Return the latest aligned frame."""
