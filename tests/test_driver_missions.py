"""Whole missions through each real driver against its simulated protocol peer (real time)."""

from __future__ import annotations

import threading
import time

import pytest

from nava3_bt.frames import Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from tests.worker_groups import ON_THE_LOOPBACK_NETWORK, TWO_AT_A_TIME

# Whole missions in wall-clock time, two at a time (scripts/test.sh), on the worker of the
# other loopback-network tests.
pytestmark = [pytest.mark.realtime, ON_THE_LOOPBACK_NETWORK, TWO_AT_A_TIME]

# Inside the tea room: a whole mission (reason, drive, scan, point, approach, look)
# in real time, in about 25 s of it rather than 35 s from the corridor.
START = Pose2D(12.0, 7.5, 1.57)


@pytest.mark.parametrize("robot", ["realman-can", "realman-tcp", "go2"])
def test_the_coffee_mission_succeeds_through_each_real_driver(robot: str) -> None:
    if robot == "go2":
        pytest.importorskip("unitree_sdk2py", reason="the go2 extra is not installed")
    mission = SimMission(
        SimMissionConfig(
            world="office", instruction="I want a cup of coffee", start=START, robot=robot
        )
    )
    assert mission.peer_robot is not None
    peer = mission.peer_robot.peer
    report = mission.run()
    assert report.success, report.failure_reason
    assert report.driver == robot and report.target_instance == "coffee_machine"
    assert report.mission_time_s == pytest.approx(report.wall_time_s, rel=0.05)  # real time
    # After the run: the driver is closed, its stream has ended and the robot stands still.
    assert mission.sim.base.command == (0.0, 0.0, 0.0)  # the robot's last order was: stop
    for _ in range(50):  # let the (now lock-step) simulator play out the deceleration
        mission.sim.step(0.02)
    assert mission.sim.base.velocity == (0.0, 0.0, 0.0)
    if robot == "realman-can":
        count = len(peer.received)
        assert peer.received[-1].linear == 0.0 and peer.received[-1].angular == 0.0
        time.sleep(0.1)
        assert len(peer.received) == count
    elif robot == "go2":
        assert peer.calls.get(1003, 0) >= 1  # StopMove
    else:
        assert peer.requests[-1][1].endswith("linear_velocity=0.000")


def test_an_estop_mid_mission_fails_it_and_leaves_the_base_stopped() -> None:
    mission = SimMission(
        SimMissionConfig(
            world="office", instruction="I want a cup of coffee", start=START, robot="realman-can"
        )
    )
    peer = mission.peer_robot.peer
    timer = threading.Timer(4.0, peer.press_estop)
    timer.start()
    try:
        report = mission.run()
    finally:
        timer.cancel()
    assert not report.success and report.failure_reason == "e-stop"
    assert report.mission_time_s < 6.0
    assert mission.sim.base.command == (0.0, 0.0, 0.0)
    # Nothing but stop after it, if anything: no driving and no turning (4 s in, it may be
    # mid-scan).
    after = [f for f in peer.received if f.time > peer.estop_time + 0.1]
    assert all(f.linear == 0.0 and f.angular == 0.0 for f in after)
