"""The RGB-D camera seam and the frame it produces."""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nava3_bt.drivers.closeable import Closeable
from nava3_bt.frames import CameraIntrinsics, Pose2D

if TYPE_CHECKING:
    from nava3_bt.drivers.robot_profile import RobotProfile


@dataclass(frozen=True)
class RGBDFrame:
    """One aligned RGB-D capture.

    depth is planar z in metres (float32); invalid pixels are NaN. `base_from_camera` is the
    4x4 transform of the camera optical frame (x right, y down, z forward) in the base frame.
    `instance_ids` exists only in simulation (ground-truth instance indices, 0 = nothing).
    `pose` is the robot's own map-pose estimate when the frame was taken, stamped by the
    executive (PanoramicScan), never the truth: what a pointer may use to place what it sees.
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: CameraIntrinsics
    base_from_camera: np.ndarray
    timestamp: float
    instance_ids: np.ndarray | None = None
    pose: Pose2D | None = None

    @property
    def valid_depth(self) -> np.ndarray:
        return np.isfinite(self.depth) & (self.depth > 0.0)


class Camera(Closeable):
    """Abstract RGB-D camera."""

    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        """The constructor's keyword arguments the profile's camera section gives."""
        camera = profile.camera
        return {
            "name": f"{profile.name}-camera",
            "mount": camera.mount,
            "serial": camera.serial,
            "width": camera.width,
            "height": camera.height,
            "fps": camera.fps,
        }

    @classmethod
    def from_profile(cls, profile: RobotProfile, **overrides: Any) -> Camera:
        return cls(**{**cls.profile_keywords(profile), **overrides})

    @property
    @abc.abstractmethod
    def intrinsics(self) -> CameraIntrinsics:
        """Intrinsics of the frames `capture` returns (depth is aligned to colour)."""

    @abc.abstractmethod
    def capture(self) -> RGBDFrame:
        """Return the latest aligned frame."""

    def capture_depth(self, decimation: int) -> RGBDFrame:
        """A decimated frame for avoidance and localisation while driving: every
        `decimation`-th pixel of a full capture, intrinsics scaled to match. Drivers that can
        produce it cheaper (a low-resolution render, a device-side filter) override this."""
        return decimated(self.capture(), decimation)


def decimated(frame: RGBDFrame, step: int) -> RGBDFrame:
    """Every `step`-th pixel of a frame (pixel centres kept), with matching intrinsics."""
    scaled = frame.intrinsics.decimated(step)
    ids = frame.instance_ids[::step, ::step] if frame.instance_ids is not None else None
    return RGBDFrame(
        rgb=frame.rgb[::step, ::step],
        depth=frame.depth[::step, ::step],
        intrinsics=scaled,
        base_from_camera=frame.base_from_camera,
        timestamp=frame.timestamp,
        instance_ids=ids,
        pose=frame.pose,
    )
