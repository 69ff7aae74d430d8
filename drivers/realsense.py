"""Intel RealSense D435i (pyrealsense2): colour + depth aligned to colour, as an RGBDFrame.

Intrinsics come from the colour stream (depth is aligned to it) and the depth scale from
the device, never from constants. Depth 0 (no data) becomes NaN, the seam's "invalid".
"""

from __future__ import annotations

import time
from typing import Any, Protocol

import numpy as np

from nava3_bt.drivers.camera import Camera, RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics, CameraMount


def _rs() -> Any:
    try:
        import pyrealsense2 as rs
    except ImportError:
        raise UserError(
            "the realsense driver needs pyrealsense2: pip install .[realsense]"
        ) from None
    return rs


class FrameSource(Protocol):
    """Where framesets come from: a pipeline on a device, or a software device in tests."""

    def device(self) -> Any: ...
    def color_profile(self) -> Any: ...
    def wait_for_frames(self, timeout_ms: int) -> Any: ...
    def stop(self) -> None: ...


class PipelineSource:
    """A pyrealsense2 pipeline with colour (bgr8) and depth (z16) streams."""

    def __init__(self, *, serial: str | None, width: int, height: int, fps: int) -> None:
        rs = _rs()
        self._pipeline = rs.pipeline()
        config = rs.config()
        if serial:
            config.enable_device(serial)
        config.enable_stream(rs.stream.color, width, height, rs.format.bgr8, fps)
        config.enable_stream(rs.stream.depth, width, height, rs.format.z16, fps)
        try:
            self._profile = self._pipeline.start(config)
        except RuntimeError as error:
            raise UserError(f"cannot start the RealSense camera ({error})") from None

    def device(self) -> Any:
        return self._profile.get_device()

    def color_profile(self) -> Any:
        return self._profile.get_stream(_rs().stream.color).as_video_stream_profile()

    def wait_for_frames(self, timeout_ms: int) -> Any:
        return self._pipeline.wait_for_frames(timeout_ms)

    def stop(self) -> None:
        self._pipeline.stop()


class RealSenseCamera(Camera):
    def __init__(
        self,
        *,
        name: str = "realsense",
        mount: CameraMount,
        serial: str | None = None,
        width: int = 640,
        height: int = 480,
        fps: int = 30,
        source: FrameSource | None = None,
        timeout_ms: int = 1000,
    ) -> None:
        rs = _rs()
        self.name = name
        self.mount = mount
        self._source = source or PipelineSource(serial=serial, width=width, height=height, fps=fps)
        self._align = rs.align(rs.stream.color)
        self._timeout_ms = timeout_ms
        self.depth_scale = float(self._source.device().first_depth_sensor().get_depth_scale())
        k = self._source.color_profile().get_intrinsics()
        self._intrinsics = CameraIntrinsics(
            width=k.width, height=k.height, fx=k.fx, fy=k.fy, cx=k.ppx, cy=k.ppy
        )
        self._base_from_camera = mount.base_from_camera()
        self._closed = False

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        aligned = self._align.process(self._next_frameset())
        color, depth = aligned.get_color_frame(), aligned.get_depth_frame()
        raw = np.asanyarray(depth.get_data())
        metres = raw.astype(np.float32) * np.float32(self.depth_scale)
        metres[raw == 0] = np.nan  # 0 = no data (too close, too far, IR shadow)
        bgr = np.asanyarray(color.get_data())
        return RGBDFrame(
            rgb=np.ascontiguousarray(bgr[..., ::-1]),
            depth=metres,
            intrinsics=self._intrinsics,
            base_from_camera=self._base_from_camera,
            timestamp=color.get_timestamp() / 1000.0,
        )

    def _next_frameset(self) -> Any:
        """The next frameset holding both colour and depth (a syncer may hand out singles)."""
        deadline = time.monotonic() + self._timeout_ms / 1000.0
        while True:
            remaining_ms = int((deadline - time.monotonic()) * 1000.0)
            if remaining_ms <= 0:
                raise TimeoutError(f"{self.name}: no frames within {self._timeout_ms} ms")
            try:
                frames = self._source.wait_for_frames(remaining_ms)
            except RuntimeError:
                continue  # librealsense's timeout; the loop decides when to give up
            if frames.get_color_frame() and frames.get_depth_frame():
                return frames

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._source.stop()
