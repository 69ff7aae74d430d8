"""The office coffee mission through the ros2 driver against the simulated ROS 2 robot (DDS on
loopback, real time), recorded as an MCAP rosbag2 and read back with rosbags."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="the ros2 extra is not installed")
pytest.importorskip("rosbags", reason="the ros2 extra is not installed")

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from nava3_bt.frames import Pose2D
from nava3_bt.mission.context import MissionSettings
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.panorama import scan_views
from nava3_bt.ros2 import mission_topics as mt
from nava3_bt.ros2.bag import BagRecorder
from tests.worker_groups import ON_THE_LOOPBACK_NETWORK, TWO_AT_A_TIME

# Whole missions in wall-clock time, two at a time (scripts/test.sh), on the worker of the
# other loopback-network tests.
pytestmark = [pytest.mark.realtime, ON_THE_LOOPBACK_NETWORK, TWO_AT_A_TIME]

# Inside the tea room: a whole mission (reason, drive, scan, point, approach, look)
# in real time, in about 25 s of it rather than 35 s from the corridor.
START = Pose2D(12.0, 7.5, 1.57)


def _types_from_bag(connections) -> object:
    """A typestore that knows only what the bag itself carries: what Foxglove decodes with."""
    store = get_typestore(Stores.EMPTY)
    for connection in connections:
        store.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
    return store


def test_the_coffee_mission_through_ros2_succeeds_and_its_bag_reads_back(tmp_path: Path) -> None:
    mission = SimMission(
        SimMissionConfig(
            world="office", instruction="I want a cup of coffee", start=START, robot="ros2"
        )
    )
    peer = mission.peer_robot.peer
    recorder = BagRecorder(tmp_path / "run-bag", mission=mission, distro="humble")
    sent: list[mt.Outgoing] = []
    write = recorder.bag.write

    def keep(topic, ros_type, message, stamp_ns):  # the real writer, and a note of what went in
        sent.append(mt.Outgoing(topic, message, stamp_ns))
        write(topic, ros_type, message, stamp_ns)

    recorder.bag.write = keep
    try:
        report = mission.run(observers=[recorder])
    finally:
        recorder.close()
    assert report.success, report.failure_reason
    assert report.driver == "ros2" and report.target_instance == "coffee_machine"
    assert report.mission_time_s == pytest.approx(report.wall_time_s, rel=0.05)  # real time
    # the robot's last order was zero, and it stands still
    assert peer.twists[-1].linear == 0.0 and peer.twists[-1].angular == 0.0
    assert mission.sim.base.command == (0.0, 0.0, 0.0)
    moving = [t.time for t in peer.twists]
    assert np.median(np.diff(moving)) == pytest.approx(0.05, abs=0.005)  # 20 Hz

    with Reader(tmp_path / "run-bag") as bag:
        topics = {c.topic: c for c in bag.connections}
        assert set(topics) == set(mt.TOPICS) - {mt.POINTED} | (
            {mt.POINTED} if any(s.topic == mt.POINTED for s in sent) else set()
        )
        for topic, connection in topics.items():
            assert connection.msgtype == mt.TOPICS[topic][0]
            assert connection.msgcount == sum(s.topic == topic for s in sent)
            assert connection.msgdef.format.name == "MSG"  # MCAP schema encoding ros2msg
        assert topics[mt.ODOM].msgcount == report.ticks
        # A whole scan: as many views as the camera's field of view needs.
        views = scan_views(MissionSettings(), mission.sim.camera.intrinsics)
        assert topics[mt.VIEW].msgcount >= views
        store = _types_from_bag(bag.connections)
        odometry = next(s for s in sent if s.topic == mt.ODOM)
        view = next(s for s in sent if s.topic == mt.VIEW)
        decoded = {}
        for connection, timestamp, raw in bag.messages():
            if connection.topic in (mt.ODOM, mt.VIEW) and connection.topic not in decoded:
                decoded[connection.topic] = (
                    timestamp,
                    store.deserialize_cdr(raw, connection.msgtype),
                )
    stamp, odom = decoded[mt.ODOM]
    assert stamp == odometry.stamp_ns
    assert odom.header.frame_id == "map" and odom.child_frame_id == "base_link"
    position = odom.pose.pose.position
    assert (position.x, position.y) == (
        odometry.message.pose.pose.position.x,
        odometry.message.pose.pose.position.y,
    )
    assert math.dist((position.x, position.y), (START.x, START.y)) < 0.05
    stamp, image = decoded[mt.VIEW]
    assert stamp == view.stamp_ns and image.encoding == "rgb8"
    pixels = image.data.reshape(image.height, image.width, 3)
    np.testing.assert_array_equal(
        pixels, np.frombuffer(view.message.data, np.uint8).reshape(pixels.shape)
    )
    assert pixels.std() > 5.0  # a rendered view, not an empty buffer
