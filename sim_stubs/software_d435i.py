"""A librealsense software device shaped like a D435i: frames pushed in, framesets out.

The RealSense driver reads it exactly as it reads a camera (device depth scale, colour
profile intrinsics, rs.align), so tests exercise librealsense's own processing blocks.
Like a camera it streams: a thread re-sends the scene last `show`n at `fps` (librealsense's
syncer releases a colour/depth pair when the next frames arrive).
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from nava3_bt.frames import CameraIntrinsics


class SoftwareD435i:
    def __init__(
        self,
        *,
        color: CameraIntrinsics,
        depth: CameraIntrinsics | None = None,
        depth_units: float = 0.001,
        fps: int = 30,
    ) -> None:
        import pyrealsense2 as rs

        self._rs = rs
        depth = depth or color
        self._device = rs.software_device()
        self._depth_sensor = self._device.add_sensor("Stereo Module")
        self._color_sensor = self._device.add_sensor("RGB Camera")
        self._depth_profile = self._depth_sensor.add_video_stream(
            self._stream(rs.stream.depth, 0, depth, rs.format.z16, 2, fps)
        )
        self._color_profile = self._color_sensor.add_video_stream(
            self._stream(rs.stream.color, 1, color, rs.format.bgr8, 3, fps)
        )
        self._depth_sensor.add_read_only_option(rs.option.depth_units, depth_units)
        identity = rs.extrinsics()
        identity.rotation = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        identity.translation = [0.0, 0.0, 0.0]
        self._depth_profile.register_extrinsics_to(self._color_profile, identity)
        self._device.create_matcher(rs.matchers.default)
        self._syncer = rs.syncer()
        self._depth_sensor.open(self._depth_profile)
        self._color_sensor.open(self._color_profile)
        self._depth_sensor.start(self._syncer)
        self._color_sensor.start(self._syncer)
        self.depth_units = depth_units
        self._frame = 0
        self._scene: tuple[np.ndarray, np.ndarray] | None = None
        self._period = 1.0 / fps
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._stream_frames, name="d435i", daemon=True)
        self._thread.start()

    def _stream(
        self, kind: Any, uid: int, k: CameraIntrinsics, fmt: Any, bpp: int, fps: int
    ) -> Any:
        rs = self._rs
        intrinsics = rs.intrinsics()
        intrinsics.width, intrinsics.height = k.width, k.height
        intrinsics.fx, intrinsics.fy, intrinsics.ppx, intrinsics.ppy = k.fx, k.fy, k.cx, k.cy
        intrinsics.model = rs.distortion.none
        intrinsics.coeffs = [0.0] * 5
        stream = rs.video_stream()
        stream.type, stream.index, stream.uid = kind, 0, uid
        stream.width, stream.height, stream.fps = k.width, k.height, fps
        stream.bpp, stream.fmt, stream.intrinsics = bpp, fmt, intrinsics
        return stream

    def show(self, rgb: np.ndarray, depth_m: np.ndarray) -> None:
        """What the camera sees from now on: RGB uint8 and depth in metres (NaN = no data)."""
        self._scene = (rgb, depth_m)

    def _stream_frames(self) -> None:
        while not self._stop.wait(self._period):
            if self._scene is not None:
                self._push(*self._scene)

    def _push(self, rgb: np.ndarray, depth_m: np.ndarray) -> None:
        rs = self._rs
        raw = np.nan_to_num(depth_m / self.depth_units, nan=0.0)
        z16 = np.clip(np.round(raw), 0, 65535).astype(np.uint16)
        bgr = np.ascontiguousarray(rgb[..., ::-1])
        self._frame += 1
        for sensor, profile, pixels, bpp in (
            (self._depth_sensor, self._depth_profile, z16, 2),
            (self._color_sensor, self._color_profile, bgr, 3),
        ):
            frame = rs.software_video_frame()
            frame.pixels, frame.bpp, frame.stride = pixels, bpp, bpp * pixels.shape[1]
            frame.timestamp = self._frame * 1000.0 / 30.0
            frame.domain = rs.timestamp_domain.hardware_clock
            frame.frame_number = self._frame
            frame.profile = profile.as_video_stream_profile()
            sensor.on_video_frame(frame)

    # -- the FrameSource the driver reads ------------------------------------------------------
    def device(self) -> Any:
        return self._device

    def color_profile(self) -> Any:
        return self._color_profile.as_video_stream_profile()

    def wait_for_frames(self, timeout_ms: int) -> Any:
        return self._syncer.wait_for_frames(timeout_ms)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        for sensor in (self._depth_sensor, self._color_sensor):
            sensor.stop()
            sensor.close()
