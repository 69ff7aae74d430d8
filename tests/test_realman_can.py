"""RealManCanBase against the simulated AgileX firmware on python-can's virtual bus."""

from __future__ import annotations

import contextlib
import itertools
import math
import time
from collections.abc import Iterator

import can
import numpy as np
import pytest

from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.drivers.realman_can import RealManCanBase, agilex_database
from nava3_bt.sim_stubs.agilex_can_peer import AgileXBasePeer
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

TRACK = 0.55
LIMITS = BaseLimits(max_linear=0.5, max_angular=1.0, max_linear_accel=1.0, max_angular_accel=2.0)
_channels = itertools.count()


@contextlib.contextmanager
def _robot(drift: OdometryDrift | None = None):
    channel = f"test-can-{next(_channels)}"
    with FloorRig(drift=drift) as rig:
        peer_bus = can.Bus(interface="virtual", channel=channel)
        host_bus = can.Bus(interface="virtual", channel=channel)
        peer = AgileXBasePeer(bus=peer_bus, base=rig.base, lock=rig.lock, track_width=TRACK)
        driver = RealManCanBase(bus=host_bus, limits=LIMITS, track_width=TRACK)
        try:
            assert wait_for(lambda: driver.health().ok), driver.health().message
            yield driver, peer, rig
        finally:
            driver.close()
            peer.close()
            host_bus.shutdown()
            peer_bus.shutdown()


@pytest.fixture
def robot() -> Iterator[tuple[RealManCanBase, AgileXBasePeer, FloorRig]]:
    with _robot() as parts:
        yield parts


def test_dbc_encodes_the_protocol_examples() -> None:
    db = agilex_database()
    motion = db.get_message_by_frame_id(0x111)
    command = {"linear_velocity": 0.15, "angular_velocity": 0.0, "lateral_velocity": 0.0}
    assert motion.encode({**command, "steering_angle": 0.0}) == bytes.fromhex("0096000000000000")
    assert motion.encode(
        {**command, "linear_velocity": -0.2, "angular_velocity": 0.5, "steering_angle": 0.0}
    ) == bytes.fromhex("ff3801f400000000")
    # 0x211 B4-5 big-endian error bits: 0x0201 = high-level comms + battery fault.
    state = db.decode_message(0x211, bytes.fromhex("000100fd02010007"), decode_choices=False)
    assert state["battery_voltage"] == pytest.approx(25.3)
    assert state["battery_fault"] == 1 and state["high_level_comms"] == 1
    assert state["motor_driver"] == 0 and state["count"] == 7
    odometry = db.decode_message(0x311, bytes.fromhex("000004d2fffffe0c"))
    assert odometry == {"left_wheel": pytest.approx(1.234), "right_wheel": pytest.approx(-0.5)}


def test_open_enters_can_mode_and_streams_zeros_at_50_hz(robot) -> None:
    _, peer, _ = robot
    assert peer.mode == 1
    start = len(peer.received)
    time.sleep(1.0)
    frames = peer.received[start:]
    assert 45 <= len(frames) <= 55
    periods = np.diff([f.time for f in frames])
    assert np.median(periods) == pytest.approx(0.02, abs=0.003)
    assert all(f.linear == 0.0 and f.angular == 0.0 for f in frames)


def test_commands_on_the_wire_are_clamped_and_ramped(robot) -> None:
    driver, peer, rig = robot
    start = len(peer.received)
    hold(1.2, lambda: driver.set_velocity(2.0, -3.0))
    frames = peer.received[start:]
    linear = np.array([f.linear for f in frames])
    angular = np.array([f.angular for f in frames])
    assert linear.max() == pytest.approx(0.5) and angular.min() == pytest.approx(-1.0)
    # Acceleration: never more than limit x period (plus one period of scheduling slack).
    steps = np.abs(np.diff(linear)) / np.maximum(np.diff([f.time for f in frames]), 0.02)
    assert steps.max() <= LIMITS.max_linear_accel * 2.0
    assert rig.base.command[0] == pytest.approx(0.5)


def test_wheel_odometry_tracks_the_base(robot) -> None:
    driver, _, rig = robot
    start = driver.pose()
    hold(1.5, lambda: driver.set_velocity(0.4, 0.6))
    driver.stop()
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
    time.sleep(0.1)
    truth = rig.base.true_pose()
    moved = driver.pose()
    travelled = math.hypot(truth.x - 10.0, truth.y - 10.0)
    assert travelled > 0.3
    assert start.x == pytest.approx(0.0, abs=1e-6)  # odometry starts at the origin given
    assert math.hypot(moved.x - (truth.x - 10.0), moved.y - (truth.y - 10.0)) < 0.02
    assert moved.yaw == pytest.approx(truth.yaw, abs=math.radians(2))


def test_wheel_odometry_counts_the_slips_not_the_true_motion() -> None:
    """The peer's odometers report what the wheels turned (drift included), never the truth:
    the driver's pose is the base's odometry, ahead of the true pose by the slips."""
    with _robot(drift=SLIPPING) as (driver, _, rig):
        truth, odometry = drive_straight_and_settle(driver, rig)
        assert_reports_odometry(driver.pose(), truth, odometry, origin=(10.0, 10.0))


def test_estop_refuses_motion_until_released(robot) -> None:
    driver, peer, rig = robot
    peer.press_estop()
    assert wait_for(lambda: driver.health().estop)
    assert not driver.health().ok and driver.health().message == "e-stop pressed"
    start = len(peer.received)
    hold(0.4, lambda: driver.set_velocity(0.3, 0.0))
    assert all(f.linear == 0.0 for f in peer.received[start:])
    assert rig.base.velocity == (0.0, 0.0, 0.0)
    peer.release_estop()
    assert wait_for(lambda: driver.health().ok)
    hold(0.5, lambda: driver.set_velocity(0.3, 0.0))
    assert peer.received[-1].linear == pytest.approx(0.3)


def test_silent_feedback_is_stale_and_stops_commands(robot) -> None:
    driver, peer, _ = robot
    hold(0.5, lambda: driver.set_velocity(0.3, 0.0))
    peer.silent = True
    assert wait_for(lambda: driver.health().stale, timeout=1.0)
    assert "no feedback from the base" in driver.health().message
    time.sleep(0.1)
    assert peer.received[-1].linear == 0.0  # refused: we do not know what the base does


def test_error_bits_are_named_faults_and_clear_faults_clears_them(robot) -> None:
    driver, peer, _ = robot
    peer.errors = {"motor_2_comms", "battery_warning"}
    assert wait_for(lambda: "motor_2_comms" in driver.health().faults)
    assert "battery_warning" not in driver.health().faults  # a warning, not a fault
    driver.clear_faults()
    assert wait_for(lambda: driver.health().ok)
    assert peer.frames_seen[0x441] == 1


def test_a_hung_executive_brings_the_base_to_a_stop(robot) -> None:
    driver, peer, _ = robot
    hold(0.6, lambda: driver.set_velocity(0.4, 0.0))
    hung_at = time.monotonic()  # the executive stops calling, the process stays alive
    assert wait_for(lambda: peer.received[-1].linear == 0.0, timeout=1.5)
    zero_at = next(f.time for f in peer.received if f.time > hung_at and f.linear == 0.0)
    # Watchdog 0.5 s, then ramping 0.4 m/s down at 1 m/s^2.
    assert 0.5 < zero_at - hung_at < 0.5 + 0.4 / LIMITS.max_linear_accel + 0.15
    assert driver._stream.running  # still streaming, now zeros


def test_close_sends_zero_and_ends_the_stream(robot) -> None:
    driver, peer, rig = robot
    hold(0.5, lambda: driver.set_velocity(0.4, 0.0))
    driver.close()
    count = len(peer.received)
    assert peer.received[-1].linear == 0.0
    time.sleep(0.2)
    assert len(peer.received) == count
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
    driver.close()  # twice is fine


def test_bus_errors_flag_health_and_never_raise() -> None:
    bus = can.Bus(interface="virtual", channel="test-can-dead")
    driver = RealManCanBase(bus=bus, limits=LIMITS, track_width=TRACK)
    bus.shutdown()  # the adapter goes away under the driver
    assert wait_for(lambda: driver.bus_errors > 0)
    driver.set_velocity(0.2, 0.0)
    health = driver.health()
    assert not health.ok and any("CAN bus error" in f for f in health.faults)
    driver.close()
