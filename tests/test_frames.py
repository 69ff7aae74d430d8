"""Frame conventions: optical -> base -> world, as the paper and REP 103 define them."""

import math

import numpy as np
import pytest

from nava3_bt.frames import (
    CameraIntrinsics,
    CameraMount,
    Pose2D,
    backproject,
    transform_points,
    world_from_base,
)


def test_level_forward_camera_matches_the_papers_axes() -> None:
    transform = CameraMount(height=1.0).base_from_camera()
    point = np.array([0.2, -0.1, 3.0])  # optical: right, up a little, 3 m ahead
    base = transform_points(transform, point)
    # x_robot = Z_cam, y_robot = -X_cam, z_robot = -Y_cam (+ mount height)
    assert base == pytest.approx([3.0, -0.2, 1.1])


def test_pitch_down_moves_the_optical_axis_below_the_horizon() -> None:
    transform = CameraMount(height=1.0, pitch_deg=30.0).base_from_camera()
    forward = transform[:3, :3] @ np.array([0.0, 0.0, 1.0])
    assert forward == pytest.approx([math.cos(math.radians(30)), 0.0, -math.sin(math.radians(30))])


def test_backprojection_is_the_pinhole_equation() -> None:
    k = CameraIntrinsics.d435i_color_640x480()
    assert backproject(k.cx, k.cy, 2.0, k) == pytest.approx([0.0, 0.0, 2.0])
    assert backproject(k.cx + 606, k.cy - 303, 2.0, k) == pytest.approx([2.0, -1.0, 2.0])


def test_world_from_base_rotates_then_translates() -> None:
    transform = world_from_base(Pose2D(1.0, 2.0, math.pi / 2))
    assert transform_points(transform, np.array([1.0, 0.0, 0.5])) == pytest.approx([1.0, 3.0, 0.5])


def test_pose_compose_and_wrap() -> None:
    pose = Pose2D(1.0, 1.0, math.radians(170)).compose(Pose2D(1.0, 0.0, math.radians(20)))
    assert pose.yaw == pytest.approx(math.radians(-170))
    assert (pose.x, pose.y) == pytest.approx(
        (1.0 + math.cos(math.radians(170)), 1.0 + math.sin(math.radians(170)))
    )
