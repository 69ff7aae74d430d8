"""The ros2 driver against the simulated ROS 2 robot over real DDS on loopback.

Each test has its own DDS domain (75..), so its topics see no other test's peer.
"""

from __future__ import annotations

import itertools
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="the ros2 extra is not installed")
pytest.importorskip("rosbags", reason="the ros2 extra is not installed")

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.drivers.ros2 import Ros2Base, Ros2Camera, decode_depth
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D
from nava3_bt.ros2.messages import message_types
from nava3_bt.ros2.settings import Ros2Settings
from nava3_bt.sim_stubs.ros2_peer import CMD_VEL_TIMEOUT, Ros2RobotPeer
from tests.driver_rig import (
    SLIPPING,
    FloorRig,
    assert_reports_odometry,
    drive_straight_and_settle,
    hold,
    wait_for,
)

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

_domains = itertools.count(75)
LIMITS = BaseLimits(max_linear=0.5, max_angular=1.0, max_linear_accel=2.0, max_angular_accel=4.0)


def _settings(**changes) -> Ros2Settings:
    return Ros2Settings(domain_id=next(_domains), network_interface="lo", **changes)


def test_the_driver_drives_the_robot_and_reads_its_map_pose_from_tf() -> None:
    settings = _settings()
    with FloorRig() as rig:
        peer = Ros2RobotPeer(base=rig.base, lock=rig.lock, settings=settings)
        base = Ros2Base(settings=settings, limits=LIMITS)
        try:
            assert wait_for(lambda: base.health().ok, 5.0), base.health().message
            assert wait_for(lambda: base.localised_by_tf, 2.0)
            hold(1.5, lambda: base.set_velocity(2.0, 0.4))  # clamped to 0.5 m/s
            assert max(t.linear for t in peer.twists) == pytest.approx(0.5)
            truth, seen = rig.base.true_pose(), base.pose()
            assert math.dist((truth.x, truth.y), (seen.x, seen.y)) < 0.05  # one odom period
            assert truth.x > 10.3
            # 20 Hz on drift-free deadlines
            times = [t.time for t in peer.twists[-20:]]
            assert np.median(np.diff(times)) == pytest.approx(0.05, abs=0.005)
        finally:
            base.close()
            peer.close()
        assert peer.twists[-1].linear == 0.0 and peer.twists[-1].angular == 0.0


def test_without_map_to_odom_the_pose_is_odometry_from_the_profile_origin() -> None:
    settings = _settings()
    origin = Pose2D(2.0, -1.0, math.pi / 2)
    with FloorRig() as rig:
        peer = Ros2RobotPeer(
            base=rig.base, lock=rig.lock, settings=settings, publish_map_to_odom=False
        )
        base = Ros2Base(settings=settings, limits=LIMITS, odom_origin=origin)
        try:
            assert wait_for(lambda: base.health().ok, 5.0)
            hold(1.0, lambda: base.set_velocity(0.5, 0.0))
            moved = rig.base.true_pose().x - 10.0
            pose = base.pose()
            assert not base.localised_by_tf
            # odometry +x is map +y when the odom frame is rotated by 90 degrees
            assert pose.x == pytest.approx(2.0, abs=0.03) and pose.y == pytest.approx(
                -1.0 + moved, abs=0.05
            )
        finally:
            base.close()
            peer.close()


def test_odom_carries_the_robot_s_odometry_not_the_truth() -> None:
    settings = _settings()
    with FloorRig(drift=SLIPPING) as rig:
        peer = Ros2RobotPeer(base=rig.base, lock=rig.lock, settings=settings)
        base = Ros2Base(settings=settings, limits=LIMITS)
        try:
            assert wait_for(lambda: base.health().ok, 5.0), base.health().message
            truth, odometry = drive_straight_and_settle(base, rig)
            assert_reports_odometry(base.pose(), truth, odometry)
        finally:
            base.close()
            peer.close()


def test_stale_odometry_stops_the_robot_and_fails_health() -> None:
    settings = _settings()
    with FloorRig() as rig:
        peer = Ros2RobotPeer(base=rig.base, lock=rig.lock, settings=settings)
        base = Ros2Base(settings=settings, limits=LIMITS)
        try:
            assert wait_for(lambda: base.health().ok, 5.0)
            hold(0.6, lambda: base.set_velocity(0.4, 0.0))
            peer.silent_odom = True
            silenced = time.monotonic()
            hold(1.0, lambda: base.set_velocity(0.4, 0.0))
            health = base.health()
            assert health.stale and not health.ok and "no /odom for" in health.message
            late = [t for t in peer.twists if t.time > silenced + settings.odom_timeout + 0.1]
            assert late and all(t.linear == 0.0 for t in late)
        finally:
            base.close()
            peer.close()


def test_a_hung_executive_is_ramped_to_zero_by_the_watchdog() -> None:
    settings = _settings()
    with FloorRig() as rig:
        peer = Ros2RobotPeer(base=rig.base, lock=rig.lock, settings=settings)
        base = Ros2Base(settings=settings, limits=LIMITS)
        try:
            assert wait_for(lambda: base.health().ok, 5.0)
            hold(0.6, lambda: base.set_velocity(0.4, 0.0))
            hung = time.monotonic()  # no more set_velocity from here
            assert wait_for(lambda: peer.twists[-1].linear == 0.0, 2.0)
            stopped = next(t.time for t in peer.twists if t.time > hung and t.linear == 0.0)
            # target dropped after command_timeout, then a 0.4 m/s ramp-down at 2 m/s^2
            assert settings.command_timeout < stopped - hung < settings.command_timeout + 0.35
            assert base.health().ok  # a quiet executive is not a fault; the stream continues
        finally:
            base.close()
            peer.close()


def test_nobody_on_cmd_vel_is_a_fault() -> None:
    base = Ros2Base(settings=_settings(), limits=LIMITS)
    try:
        time.sleep(0.2)
        health = base.health()
        assert "no subscriber on /cmd_vel" in health.faults and not health.ok
        assert health.message == "no /odom yet"
    finally:
        base.close()


class _PatternCamera:
    """A camera that sees a fixed pattern: what the peer publishes is known exactly."""

    def __init__(self) -> None:
        rng = np.random.default_rng(3)
        self.rgb = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
        self.depth = rng.uniform(0.3, 6.0, (48, 64)).astype(np.float32)
        self.depth[5, 7] = np.nan  # no data
        self.intrinsics = CameraIntrinsics(64, 48, 50.0, 51.0, 31.5, 23.5)

    def capture(self) -> RGBDFrame:
        return RGBDFrame(self.rgb, self.depth, self.intrinsics, np.eye(4), time.time())


def test_the_camera_pairs_colour_and_aligned_depth_from_realsense_ros_topics() -> None:
    settings = _settings()
    pattern = _PatternCamera()
    with FloorRig() as rig:
        peer = Ros2RobotPeer(
            base=rig.base, lock=rig.lock, settings=settings, camera=pattern, camera_fps=10.0
        )
        camera = Ros2Camera(mount=CameraMount(height=1.0), settings=settings)
        try:
            asked = time.time()
            frame = camera.capture()
            assert frame.timestamp >= asked  # taken after the call, not a stale one
            assert camera.intrinsics == pattern.intrinsics
            np.testing.assert_array_equal(frame.rgb, pattern.rgb)
            valid = np.isfinite(pattern.depth)
            np.testing.assert_allclose(frame.depth[valid], pattern.depth[valid], atol=0.0005)
            assert np.isnan(frame.depth[5, 7])
            assert camera.image_age() < 0.5
            peer.silent_images = True
            time.sleep(0.3)
            with pytest.raises(TimeoutError, match="no colour/depth pair"):
                camera.capture()
        finally:
            camera.close()
            peer.close()


def test_32fc1_depth_in_metres_decodes_too() -> None:
    types = message_types()
    metres = np.array([[1.25, 0.0], [np.nan, 3.5]], dtype="<f4")
    message = types.new("sensor_msgs/msg/Image", height=2, width=2, encoding="32FC1", step=8)
    message.data = metres.tobytes()
    decoded = decode_depth(message)
    assert decoded[0, 0] == 1.25 and decoded[1, 1] == 3.5
    assert np.isnan(decoded[0, 1]) and np.isnan(decoded[1, 0])


KILL_CHILD = """
import time
from nava3_bt.drivers.ros2 import Ros2Base
from nava3_bt.ros2.settings import Ros2Settings
base = Ros2Base(settings=Ros2Settings(domain_id={domain}, network_interface="lo"))
while True:  # a ticking executive, until it is killed
    base.set_velocity(0.4, 0.0)
    time.sleep(0.05)
"""


def test_a_killed_executive_stops_the_robot_at_the_controllers_cmd_vel_timeout() -> None:
    settings = _settings()
    with FloorRig() as rig:
        peer = Ros2RobotPeer(base=rig.base, lock=rig.lock, settings=settings)
        child = subprocess.Popen(
            [sys.executable, "-c", textwrap.dedent(KILL_CHILD.format(domain=settings.domain_id))],
            stderr=subprocess.PIPE,
        )
        try:
            assert wait_for(lambda: rig.base.velocity[0] > 0.35, timeout=20.0), "never drove"
            killed_at = time.monotonic()
            os.kill(child.pid, signal.SIGKILL)
            assert wait_for(lambda: rig.base.command == (0.0, 0.0, 0.0), timeout=3.0)
            latency = time.monotonic() - killed_at
            child.wait(timeout=5)
            last_twist = peer.twists[-1].time
            print(f"stop latency after SIGKILL: {latency * 1000:.0f} ms")
        finally:
            if child.poll() is None:
                child.kill()
            peer.close()
    assert last_twist < killed_at + 0.06  # cmd_vel ended with the process (one period)
    # the controller's timeout after the last Twist, plus one of the peer's 50 Hz checks
    assert CMD_VEL_TIMEOUT - 0.06 < latency < CMD_VEL_TIMEOUT + 0.1
