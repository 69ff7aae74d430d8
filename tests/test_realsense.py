"""RealSenseCamera on librealsense's software device: alignment, depth scale, holes, colour order."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pyrealsense2", reason="the realsense extra is not installed")

from nava3_bt.drivers.realsense import RealSenseCamera
from nava3_bt.frames import CameraIntrinsics, CameraMount
from nava3_bt.sim_stubs.software_d435i import SoftwareD435i

COLOR = CameraIntrinsics(width=640, height=480, fx=606.0, fy=605.0, cx=335.0, cy=239.0)


def _scene() -> tuple[np.ndarray, np.ndarray]:
    rgb = np.zeros((480, 640, 3), np.uint8)
    rgb[..., 0] = 200  # red
    rgb[:, 320:, 2] = 90  # blue on the right half
    depth = np.full((480, 640), 2.0, np.float32)
    depth[100:140, 200:260] = np.nan  # a hole (IR shadow)
    depth[300:, :] = 1.25
    return rgb, depth


@pytest.mark.parametrize("depth_units", [0.001, 0.0001])
def test_capture_returns_metres_rgb_and_device_intrinsics(depth_units: float) -> None:
    device = SoftwareD435i(color=COLOR, depth_units=depth_units)
    camera = RealSenseCamera(mount=CameraMount(height=1.0, pitch_deg=10.0), source=device)
    try:
        assert camera.depth_scale == pytest.approx(depth_units)
        assert camera.intrinsics == CameraIntrinsics(640, 480, 606.0, 605.0, 335.0, 239.0)
        rgb, depth = _scene()
        device.show(rgb, depth)
        frame = camera.capture()
        assert frame.rgb.shape == (480, 640, 3)
        assert tuple(frame.rgb[10, 10]) == (200, 0, 0) and tuple(frame.rgb[10, 400]) == (200, 0, 90)
        # rs.align leaves a sparse grid of unfilled pixels even for identical intrinsics.
        top, bottom = frame.depth[:90], frame.depth[310:]
        assert np.nanmedian(top) == pytest.approx(2.0, abs=2 * depth_units)
        assert np.nanmedian(bottom) == pytest.approx(1.25, abs=2 * depth_units)
        assert np.nanmax(np.abs(top - 2.0)) <= 2 * depth_units
        assert frame.valid_depth[:90].mean() > 0.85
        assert np.isnan(frame.depth[105:135, 205:255]).all()  # the hole stays a hole
        assert not frame.valid_depth[120, 230]
        assert np.isclose(
            frame.base_from_camera, CameraMount(height=1.0, pitch_deg=10.0).base_from_camera()
        ).all()
    finally:
        camera.close()


def test_depth_from_another_stream_is_aligned_to_colour() -> None:
    # Depth at 424x240 with its own intrinsics (same optical centre): aligned to colour size.
    depth_k = CameraIntrinsics(
        width=424, height=240, fx=303.0 * 424 / 320, fy=302.5, cx=211.5, cy=119.5
    )
    device = SoftwareD435i(color=COLOR, depth=depth_k)
    camera = RealSenseCamera(mount=CameraMount(), source=device)
    try:
        rgb = np.full((480, 640, 3), 50, np.uint8)
        device.show(rgb, np.full((240, 424), 3.0, np.float32))
        frame = camera.capture()
        assert frame.depth.shape == (480, 640)
        assert np.nanmedian(frame.depth[200:280, 300:370]) == pytest.approx(3.0, abs=0.002)
        assert np.isfinite(frame.depth).mean() > 0.8  # the plane covers most of the colour view
    finally:
        camera.close()


def test_no_frames_is_a_timeout_not_a_hang() -> None:
    device = SoftwareD435i(color=COLOR)
    camera = RealSenseCamera(mount=CameraMount(), source=device, timeout_ms=200)
    try:
        with pytest.raises(TimeoutError, match="no frames within 200 ms"):
            camera.capture()
    finally:
        camera.close()
