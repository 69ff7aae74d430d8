"""What a running mission shows to ROS tools, as ROS 2 messages: the robot's path, the
target and waypoint markers, the annotated map view, each captured camera view, the view
the Pointing-VLM pointed in, the tree's changed leaves as text, and odometry and cmd_vel.

One source, two sinks: the DDS publisher (`--ros2-publish`) and the rosbag2 recorder
(`--record-bag`) take the same messages on the same topics, so a bag replays into Foxglove
or RViz exactly as the live mission looked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import py_trees

from nava3_bt.blackboard import mission_value
from nava3_bt.frames import Pose2D
from nava3_bt.mission.assembly import perception_kind
from nava3_bt.ros2.messages import MessageTypes
from nava3_bt.ros2.settings import MAP_QOS, SENSOR_DATA, QosSettings

PATH, MARKERS, ANNOTATED, VIEW, POINTED, STATUS, ODOM, CMD_VEL = (
    "/nava3/path",
    "/nava3/markers",
    "/nava3/annotated_view",
    "/nava3/camera/color/image_raw",
    "/nava3/pointed_image",
    "/nava3/status",
    "/nava3/odom",
    "/nava3/cmd_vel",
)
# topic -> (ROS type, QoS offered); the annotated view is latched like /map.
TOPICS: dict[str, tuple[str, QosSettings]] = {
    PATH: ("nav_msgs/msg/Path", QosSettings(depth=1)),
    MARKERS: ("visualization_msgs/msg/MarkerArray", QosSettings(depth=1)),
    ANNOTATED: ("sensor_msgs/msg/Image", MAP_QOS),
    VIEW: ("sensor_msgs/msg/Image", SENSOR_DATA),
    POINTED: ("sensor_msgs/msg/Image", QosSettings(depth=1)),
    STATUS: ("std_msgs/msg/String", QosSettings(depth=100)),
    ODOM: ("nav_msgs/msg/Odometry", QosSettings()),
    CMD_VEL: ("geometry_msgs/msg/Twist", QosSettings()),
}
PATH_PERIOD = 1.0  # s between Path messages: each carries the whole path so far
MARKER_SPHERE, MARKER_CYLINDER, MARKER_ADD = 2, 3, 0


def perception_line(kind: str) -> str:
    """The status topic's first line: SIMULATED perception or the pointer's backend."""
    return f"perception: {kind}"


@dataclass(frozen=True)
class Outgoing:
    topic: str
    message: Any
    stamp_ns: int


def commanded_velocity(base: Any) -> tuple[float, float, float] | None:
    """(linear, lateral, angular) the base is being told now, where the base says so."""
    sent = getattr(base, "sent", None)  # the ros2 driver keeps what it published
    if sent:
        velocity = sent[-1][1]
        return velocity.linear, velocity.lateral, velocity.angular
    command = getattr(base, "command", None)  # the simulator's kinematic base
    if isinstance(command, tuple) and len(command) == 3:
        return command
    ramp = getattr(base, "_ramp", None)  # the other RampedBase drivers: the ramp's output
    if ramp is not None:
        out = ramp.output
        return out.linear, out.lateral, out.angular
    return None


class TopicMessages:
    """The messages of TOPICS built from plain values (poses, points, RGB arrays): the live
    mission's and a recording's (`nava3 replay --to-bag`), so both bags look the same."""

    def __init__(self, types: MessageTypes, frames: dict[str, str]) -> None:
        self.types = types
        self.frames = frames
        self._poses: list[tuple[int, Pose2D]] = []  # (stamp ns, pose) for the Path

    def header(self, message_header: Any, stamp_ns: int, frame_id: str) -> Any:
        message_header.stamp.sec, message_header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        message_header.frame_id = frame_id
        return message_header

    def pose_into(self, target: Any, pose: Pose2D) -> None:
        target.position.x, target.position.y = pose.x, pose.y
        q = target.orientation
        q.z, q.w = math.sin(pose.yaw / 2.0), math.cos(pose.yaw / 2.0)

    def odometry(self, pose: Pose2D, stamp_ns: int) -> Any:
        message = self.types.new("nav_msgs/msg/Odometry", child_frame_id=self.frames["base"])
        self.header(message.header, stamp_ns, self.frames["map"])
        self.pose_into(message.pose.pose, pose)
        return message

    def twist(self, velocity: tuple[float, float, float]) -> Any:
        twist = self.types.new("geometry_msgs/msg/Twist")
        twist.linear.x, twist.linear.y, twist.angular.z = velocity
        return twist

    def path(self, stamp_ns: int) -> Any:
        message = self.types.new("nav_msgs/msg/Path")
        self.header(message.header, stamp_ns, self.frames["map"])
        for when, pose in self._poses:
            stamped = self.types.new("geometry_msgs/msg/PoseStamped")
            self.header(stamped.header, when, self.frames["map"])
            self.pose_into(stamped.pose, pose)
            message.poses.append(stamped)
        return message

    def image(self, rgb: np.ndarray, stamp_ns: int, frame_id: str) -> Any:
        height, width = rgb.shape[:2]
        message = self.types.new(
            "sensor_msgs/msg/Image", height=height, width=width, encoding="rgb8", step=width * 3
        )
        self.header(message.header, stamp_ns, frame_id)
        message.data = np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()
        return message

    def marker_array(self, state: tuple, stamp_ns: int) -> Any:
        """Target (red sphere), waypoint (blue cylinder), planned point (green sphere)."""
        looks = (
            ("target", MARKER_SPHERE, (1.0, 0.1, 0.1), 0.4),
            ("waypoint", MARKER_CYLINDER, (0.1, 0.3, 1.0), 0.3),
            ("planned_point", MARKER_SPHERE, (0.1, 0.8, 0.2), 0.25),
        )
        markers = []
        for index, ((ns, kind, colour, size), point) in enumerate(zip(looks, state, strict=True)):
            marker = self.types.new("visualization_msgs/msg/Marker", ns=ns, id=index, type=kind)
            self.header(marker.header, stamp_ns, self.frames["map"])
            marker.action = MARKER_ADD if point is not None else 2  # 2 = DELETE
            if point is not None:
                marker.pose.position.x, marker.pose.position.y = point
                marker.pose.position.z = size / 2.0
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = marker.scale.z = size
            marker.color.r, marker.color.g, marker.color.b = colour
            marker.color.a = 1.0
            markers.append(marker)
        return self.types.new("visualization_msgs/msg/MarkerArray", markers=markers)


class MissionTopics(TopicMessages):
    """Turns the mission's state after each tick into the messages that changed."""

    def __init__(
        self,
        *,
        types: MessageTypes,
        root: py_trees.behaviour.Behaviour,
        context: Any,
        annotated: np.ndarray | None,
        epoch: float,
        frames: dict[str, str],
    ) -> None:
        super().__init__(types, frames)
        self.context = context
        self.annotated = annotated
        self.epoch = epoch  # wall time of mission time 0: stamps are epoch time, as in ROS
        self.leaves = [n for n in root.iterate() if not n.children]
        self._leaf_state: dict[str, tuple[str, str]] = {}
        self._last_path = -math.inf
        self._markers: tuple | None = None
        self._views_sent: set[int] = set()
        self._detection: int | None = None
        self._sent_annotated = False
        self._sent_perception = False

    def stamp_ns(self) -> int:
        return int((self.epoch + self.context.clock.now()) * 1e9)

    def tick(self) -> list[Outgoing]:
        now_ns = self.stamp_ns()
        out: list[Outgoing] = []

        def emit(topic: str, message: Any) -> None:
            out.append(Outgoing(topic, message, now_ns))

        if not self._sent_perception:  # what pointed, before anything it pointed at
            self._sent_perception = True
            line = perception_line(perception_kind(self.context.pointer))
            emit(STATUS, self.types.new("std_msgs/msg/String", data=line))
        if not self._sent_annotated and self.annotated is not None:
            self._sent_annotated = True
            emit(ANNOTATED, self.image(self.annotated, now_ns, self.frames["map"]))
        pose = self.context.base.pose()
        emit(ODOM, self.odometry(pose, now_ns))
        velocity = commanded_velocity(self.context.base)
        if velocity is not None:
            emit(CMD_VEL, self.twist(velocity))
        moved = (
            not self._poses
            or math.dist((pose.x, pose.y), (self._poses[-1][1].x, self._poses[-1][1].y)) > 0.02
        )
        if moved:
            self._poses.append((now_ns, pose))
        if moved and now_ns / 1e9 - self._last_path >= PATH_PERIOD:
            self._last_path = now_ns / 1e9
            emit(PATH, self.path(now_ns))
        markers = self._marker_state()
        if markers != self._markers:
            self._markers = markers
            emit(MARKERS, self.marker_array(markers, now_ns))
        for view in mission_value("scan") or []:
            if id(view.frame) not in self._views_sent:
                self._views_sent.add(id(view.frame))
                emit(VIEW, self.image(view.frame.rgb, now_ns, "camera_color_optical_frame"))
        detection = mission_value("detection")
        if detection is not None and id(detection) != self._detection:
            self._detection = id(detection)
            emit(POINTED, self.image(pointed(detection), now_ns, "camera_color_optical_frame"))
        for line in self._changed_leaves():
            emit(STATUS, self.types.new("std_msgs/msg/String", data=line))
        return out

    def final(self) -> list[Outgoing]:
        """The whole path once more at the end (the last period may not have had one)."""
        now_ns = self.stamp_ns()
        return [Outgoing(PATH, self.path(now_ns), now_ns)] if self._poses else []

    def _marker_state(self) -> tuple:
        target = mission_value("target_position")
        waypoint = mission_value("waypoint")
        planned = mission_value("planned_point")
        return tuple(
            None if p is None else (round(float(p[0]), 3), round(float(p[1]), 3))
            for p in (target, waypoint, planned)
        )

    def _changed_leaves(self) -> list[str]:
        lines = []
        for leaf in self.leaves:
            state = (leaf.status.value, leaf.feedback_message)
            if self._leaf_state.get(leaf.name) != state:
                self._leaf_state[leaf.name] = state
                lines.append(status_line(leaf.name, *state))
        return lines


def status_line(name: str, status: str, message: str) -> str:
    """One /nava3/status line: `Name: STATUS -- message`."""
    return f"{name}: {status}" + (f" -- {message}" if message else "")


def pointed(detection: Any) -> np.ndarray:
    """The view the Pointing-VLM answered on, with its points drawn (as the report shows)."""
    return draw_points(detection.view.frame.rgb, detection.points)


def draw_points(rgb: np.ndarray, points: Any) -> np.ndarray:
    """A copy of `rgb` with the pointer's (u, v) points circled."""
    image = np.ascontiguousarray(rgb).copy()
    for u, v in points:
        cv2.circle(image, (round(u), round(v)), 6, (255, 40, 40), 2, cv2.LINE_AA)
    return image
