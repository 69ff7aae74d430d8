"""Go2Base (real SportClient) against the simulated sport service on DDS loopback."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator

import numpy as np
import pytest

pytest.importorskip("unitree_sdk2py", reason="the go2 extra is not installed")

from nava3_bt.drivers.go2 import Go2Base
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.sim_stubs.go2_sport_peer import BALANCE_STAND, STOP_MOVE, Go2SportPeer
from tests.driver_rig import (
    SLIPPING,
    FloorRig,
    assert_reports_odometry,
    drive_straight_and_settle,
    hold,
    wait_for,
)

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

DOMAIN = 73  # non-zero: never a real robot's default domain
LIMITS = BaseLimits(
    max_linear=1.0, max_lateral=0.5, max_angular=1.5, max_linear_accel=2.0, max_angular_accel=4.0
)


def _robot(stand_locked: bool = False, limits: BaseLimits = LIMITS, drift=None):
    rig = FloorRig(model="holonomic", drift=drift).__enter__()
    peer = Go2SportPeer(
        base=rig.base,
        lock=rig.lock,
        domain_id=DOMAIN,
        network_interface="lo",
        stand_locked=stand_locked,
    )
    driver = Go2Base(domain_id=DOMAIN, network_interface="lo", limits=limits)
    return driver, peer, rig


@pytest.fixture
def robot() -> Iterator[tuple[Go2Base, Go2SportPeer, FloorRig]]:
    driver, peer, rig = _robot()
    try:
        assert wait_for(lambda: driver.health().ok, timeout=5.0), driver.health().message
        yield driver, peer, rig
    finally:
        driver.close()
        peer.close()
        rig.__exit__()


def test_move_is_resent_at_20_hz_while_moving_and_stop_move_ends_it(robot) -> None:
    driver, peer, rig = robot
    time.sleep(0.3)
    assert peer.moves == []  # standing still sends nothing
    hold(1.5, lambda: driver.set_velocity(0.6, 0.3, 0.2))
    moves = peer.moves[:]
    gaps = np.diff([m.time for m in moves])
    assert len(moves) >= 25 and gaps.max() < 0.1  # >= 10 Hz with margin
    assert moves[-1].vx == pytest.approx(0.6) and moves[-1].vyaw == pytest.approx(0.3)
    assert moves[-1].vy == pytest.approx(0.2)
    assert rig.base.velocity[0] == pytest.approx(0.6, abs=0.05)
    driver.stop()
    assert wait_for(lambda: peer.calls.get(STOP_MOVE, 0) == 1)
    count = len(peer.moves)
    time.sleep(0.3)
    assert len(peer.moves) <= count + 1


def test_envelope_and_acceleration_limits() -> None:
    loose = BaseLimits(
        max_linear=9.0,
        max_lateral=9.0,
        max_angular=9.0,
        max_linear_accel=4.0,
        max_angular_accel=9.0,
    )
    driver, peer, rig = _robot(limits=loose)
    try:
        assert wait_for(lambda: driver.health().ok, timeout=5.0)
        hold(1.5, lambda: driver.set_velocity(-9.0, 9.0, 9.0))
        vx = np.array([m.vx for m in peer.moves])
        assert vx.min() == pytest.approx(-2.5)  # the sport API's reverse limit
        assert max(m.vy for m in peer.moves) == pytest.approx(1.0)
        assert max(m.vyaw for m in peer.moves) == pytest.approx(4.0)
        times = np.array([m.time for m in peer.moves])
        accel = np.abs(np.diff(vx)) / np.maximum(np.diff(times), 0.05)
        assert accel.max() <= 4.0 * 1.6  # the ramp, with scheduling slack
    finally:
        driver.close()
        peer.close()
        rig.__exit__()


def test_pose_comes_from_sportmodestate(robot) -> None:
    driver, _, rig = robot
    hold(1.2, lambda: driver.set_velocity(0.5, 0.5, 0.0))
    driver.stop()
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
    time.sleep(0.1)
    truth, pose = rig.base.true_pose(), driver.pose()
    assert math.hypot(truth.x - 10.0, truth.y - 10.0) > 0.3
    assert pose.x == pytest.approx(truth.x - 10.0, abs=0.01)
    assert pose.y == pytest.approx(truth.y - 10.0, abs=0.01)
    assert pose.yaw == pytest.approx(truth.yaw, abs=0.01)


def test_sportmodestate_reports_odometry_not_the_truth() -> None:
    """With slipping feet the state topic carries the robot's odometry, never its true pose."""
    driver, peer, rig = _robot(drift=SLIPPING)
    try:
        assert wait_for(lambda: driver.health().ok, timeout=5.0), driver.health().message
        truth, odometry = drive_straight_and_settle(driver, rig)
        assert_reports_odometry(driver.pose(), truth, odometry, origin=(10.0, 10.0))
    finally:
        driver.close()
        peer.close()
        rig.__exit__()


def test_stand_lock_gets_balance_stand_before_move() -> None:
    driver, peer, rig = _robot(stand_locked=True)
    try:
        assert wait_for(lambda: "stand-locked" in driver.health().message, timeout=5.0)
        hold(1.0, lambda: driver.set_velocity(0.4, 0.0))
        assert peer.calls.get(BALANCE_STAND) == 1
        assert not peer.stand_locked
        assert peer.moves and rig.base.velocity[0] > 0.2
    finally:
        driver.close()
        peer.close()
        rig.__exit__()


def test_silent_state_topic_is_stale_and_stops_the_robot(robot) -> None:
    driver, peer, rig = robot
    hold(0.5, lambda: driver.set_velocity(0.5, 0.0))
    peer.silent = True
    assert wait_for(lambda: driver.health().stale, timeout=1.0)
    assert wait_for(lambda: peer.calls.get(STOP_MOVE, 0) >= 1, timeout=1.0)
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))


def test_hung_executive_and_close_leave_the_robot_stopped(robot) -> None:
    driver, peer, rig = robot
    hold(0.6, lambda: driver.set_velocity(0.5, 0.0))
    hung_at = time.monotonic()
    assert wait_for(lambda: peer.calls.get(STOP_MOVE, 0) >= 1, timeout=2.0)
    stopped_after = time.monotonic() - hung_at
    assert 0.5 < stopped_after < 0.5 + 0.5 / LIMITS.max_linear_accel + 0.2
    hold(0.4, lambda: driver.set_velocity(0.5, 0.0))
    driver.close()
    count, stops = len(peer.moves), peer.calls[STOP_MOVE]
    time.sleep(0.3)
    assert len(peer.moves) == count and stops >= 2
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
