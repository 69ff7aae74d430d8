"""RealManTcpBase against the simulated chassis API server on 127.0.0.1."""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator

import pytest

from nava3_bt.drivers.base import NavigationState
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.drivers.realman_tcp import ChassisConnection, ChassisError, RealManTcpBase
from nava3_bt.frames import Pose2D
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.sim_stubs.chassis_tcp_peer import ChassisTcpPeer
from nava3_bt.sim_stubs.kinematic_base import OdometryDrift
from tests.driver_rig import (
    SLIPPING,
    FloorRig,
    assert_reports_odometry,
    drive_straight_and_settle,
    hold,
    wait_for,
)

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

LIMITS = BaseLimits(max_linear=0.5, max_angular=1.0, max_linear_accel=1.0, max_angular_accel=2.0)


@contextlib.contextmanager
def _robot(drift: OdometryDrift | None = None):
    with FloorRig(drift=drift) as rig:
        planner = GridPlanner(rig.base._grid, PlannerSettings(robot_radius=0.3))
        peer = ChassisTcpPeer(base=rig.base, lock=rig.lock, planner=planner)
        host, port = peer.address
        driver = RealManTcpBase(host=host, port=port, limits=LIMITS)
        try:
            assert wait_for(lambda: driver.health().ok), driver.health().message
            yield driver, peer, rig
        finally:
            driver.close()
            peer.close()


@pytest.fixture
def robot() -> Iterator[tuple[RealManTcpBase, ChassisTcpPeer, FloorRig]]:
    with _robot() as parts:
        yield parts


def test_status_gives_the_chassis_pose(robot) -> None:
    driver, peer, _ = robot
    pose = driver.pose()
    assert (pose.x, pose.y, pose.yaw) == pytest.approx((10.0, 10.0, 0.0))
    assert any(path == "/api/robot_status" for _, path in peer.requests)


def test_go_to_lets_the_chassis_navigate_and_reports_success(robot) -> None:
    driver, peer, _ = robot
    driver.go_to(Pose2D(11.5, 10.8, 0.5))
    assert wait_for(lambda: driver.navigation_status().state == NavigationState.ACTIVE)
    assert wait_for(
        lambda: driver.navigation_status().state == NavigationState.SUCCEEDED, timeout=15
    )
    pose = driver.pose()
    assert math.hypot(pose.x - 11.5, pose.y - 10.8) < 0.3
    assert any(p.startswith("/api/move?location=11.500,10.800,0.500") for _, p in peer.requests)


def test_stop_cancels_navigation(robot) -> None:
    driver, peer, rig = robot
    driver.go_to(Pose2D(14.0, 10.0, 0.0))
    assert wait_for(lambda: rig.base.velocity[0] > 0.1, timeout=5)
    driver.stop()
    assert wait_for(lambda: driver.navigation_status().state == NavigationState.CANCELED)
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
    assert any(p == "/api/move/cancel" for _, p in peer.requests)


def test_joystick_velocity_is_clamped_streamed_and_zeroed(robot) -> None:
    driver, peer, rig = robot
    hold(1.2, lambda: driver.set_velocity(3.0, 0.0))
    joy = [p for _, p in peer.requests if p.startswith("/api/joy_control")]
    assert len(joy) >= 9  # 10 Hz
    assert joy[-1] == "/api/joy_control?angular_velocity=0.000&linear_velocity=0.500"
    assert rig.base.velocity[0] == pytest.approx(0.5, abs=0.05)
    hung_at = time.monotonic()  # the executive stops asking: the watchdog ramps to zero
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0), timeout=2.0)
    assert time.monotonic() - hung_at < 0.5 + 0.5 / LIMITS.max_linear_accel + 0.6
    last = [p for _, p in peer.requests if p.startswith("/api/joy_control")][-1]
    assert last.endswith("linear_velocity=0.000")


def test_the_chassis_reports_its_odometry_not_the_truth() -> None:
    """The simulated chassis has no lidar: the pose it reports is its odometry, slips and
    all; a chassis reporting the true pose would hand the executive the world's truth."""
    with _robot(drift=SLIPPING) as (driver, _, rig):
        truth, odometry = drive_straight_and_settle(driver, rig)
        assert_reports_odometry(driver.pose(), truth, odometry)


def test_estop_refuses_motion(robot) -> None:
    driver, peer, rig = robot
    peer.estop = True
    assert wait_for(lambda: driver.health().estop)
    hold(0.5, lambda: driver.set_velocity(0.4, 0.0))
    assert rig.base.velocity == (0.0, 0.0, 0.0)
    assert not driver.health().ok


def test_a_slow_chassis_goes_stale_and_the_driver_reconnects(robot) -> None:
    driver, peer, _ = robot
    peer.reply_delay = 1.5
    assert wait_for(lambda: driver.health().stale, timeout=3.0)
    assert "timed out" in driver.health().message or "no chassis status" in driver.health().message
    peer.reply_delay = 0.0
    assert wait_for(lambda: driver.health().ok, timeout=5.0), driver.health().message


def test_close_cancels_and_sends_zero_velocity(robot) -> None:
    driver, peer, rig = robot
    driver.go_to(Pose2D(14.0, 10.0, 0.0))
    assert wait_for(lambda: rig.base.velocity[0] > 0.1, timeout=5)
    driver.close()
    paths = [p for _, p in peer.requests]
    assert paths[-2:] == [
        "/api/move/cancel",
        "/api/joy_control?angular_velocity=0.000&linear_velocity=0.000",
    ]
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))


def test_connection_errors_are_clear() -> None:
    connection = ChassisConnection("127.0.0.1", 1, timeout=0.5)  # nothing listens on port 1
    with pytest.raises(OSError):
        connection.request("/api/robot_status")


def test_a_refused_request_raises_a_chassis_error(robot) -> None:
    _, peer, _ = robot
    connection = ChassisConnection(*peer.address, timeout=1.0)
    with pytest.raises(ChassisError, match="unknown command"):
        connection.request("/api/self_destruct")
    assert connection.request("/api/robot_status")["power_percent"] == 87
    connection.close()
