"""A simulated ROS 2 robot on DDS: the sim base behind /cmd_vel, /odom and /tf, and (when
given a camera) realsense-ros's colour, aligned depth and CameraInfo topics.

Like a ROS 2 base controller (diff_drive_controller) it zeroes the wheels when no Twist came
for `cmd_vel_timeout` (0.5 s), publishes odometry in the frame it started in and
`odom -> base_link` on tf, and like AMCL `map -> odom` (its start pose), so a driver that
reads tf sees the map pose. Tests can silence odometry, tf or images.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import Pose2D, wrap_angle
from nava3_bt.ros2 import dds
from nava3_bt.ros2.messages import message_types
from nava3_bt.ros2.settings import Ros2Settings
from nava3_bt.sim_stubs.kinematic_base import KinematicBase

CMD_VEL_TIMEOUT = 0.5  # s: diff_drive_controller's default cmd_vel_timeout


@dataclass(frozen=True)
class ReceivedTwist:
    time: float
    linear: float
    lateral: float
    angular: float


def quaternion_z(yaw: float, q: Any) -> Any:
    q.x, q.y, q.z, q.w = 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)
    return q


def fill_stamp(header: Any, wall_time: float, frame_id: str) -> Any:
    header.stamp.sec, header.stamp.nanosec = dds.stamp(wall_time)
    header.frame_id = frame_id
    return header


def colour_message(types: Any, rgb: np.ndarray, wall_time: float, frame_id: str) -> Any:
    height, width = rgb.shape[:2]
    message = types.new("sensor_msgs/msg/Image", height=height, width=width, encoding="rgb8")
    fill_stamp(message.header, wall_time, frame_id)
    message.step = width * 3
    message.data = np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()
    return message


def depth_message(types: Any, depth_m: np.ndarray, wall_time: float, frame_id: str) -> Any:
    """realsense-ros's aligned depth: 16UC1 millimetres, 0 = no data."""
    height, width = depth_m.shape
    millimetres = np.clip(np.round(np.nan_to_num(depth_m, nan=0.0) * 1000.0), 0, 65535)
    message = types.new("sensor_msgs/msg/Image", height=height, width=width, encoding="16UC1")
    fill_stamp(message.header, wall_time, frame_id)
    message.step = width * 2
    message.data = millimetres.astype("<u2").tobytes()
    return message


def camera_info_message(types: Any, frame: RGBDFrame, wall_time: float, frame_id: str) -> Any:
    k = frame.intrinsics
    message = types.new("sensor_msgs/msg/CameraInfo", height=k.height, width=k.width)
    fill_stamp(message.header, wall_time, frame_id)
    message.distortion_model = "plumb_bob"
    message.d = [0.0] * 5
    message.k = [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0]
    message.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    message.p = [k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return message


class Ros2RobotPeer:
    def __init__(
        self,
        *,
        base: KinematicBase,
        lock: threading.Lock,
        settings: Ros2Settings,
        camera: Any = None,
        camera_fps: float = 5.0,
        odom_rate_hz: float = 50.0,
        publish_map_to_odom: bool = True,
    ) -> None:
        self.base = base
        self.lock = lock
        self.settings = settings
        self.types = message_types(settings.distro)
        self.silent_odom = False
        self.silent_tf = False
        self.silent_images = False
        self.publish_map_to_odom = publish_map_to_odom
        self.twists: list[ReceivedTwist] = []
        self._origin = base.pose()
        self._last_twist = -math.inf
        self._endpoints = dds.TopicEndpoints(settings.domain_id, settings.network_interface)
        self._endpoints.reader(
            settings.topic("cmd_vel"), self.types["geometry_msgs/msg/Twist"], self._on_twist
        )
        self._odom = self._endpoints.writer(
            settings.topic("odom"), self.types["nav_msgs/msg/Odometry"]
        )
        self._tf = self._endpoints.writer(
            settings.topic("tf"), self.types["tf2_msgs/msg/TFMessage"]
        )
        self._stop = threading.Event()
        self._threads = [
            threading.Thread(
                target=self._run_base,
                args=(1.0 / odom_rate_hz,),
                name="ros2-peer-base",
                daemon=True,
            )
        ]
        self.camera = camera
        if camera is not None:
            image = self.types["sensor_msgs/msg/Image"]
            self._colour = self._endpoints.writer(settings.topic("color"), image)
            self._depth = self._endpoints.writer(settings.topic("depth"), image)
            self._info = self._endpoints.writer(
                settings.topic("camera_info"), self.types["sensor_msgs/msg/CameraInfo"]
            )
            self._threads.append(
                threading.Thread(
                    target=self._run_camera,
                    args=(1.0 / camera_fps,),
                    name="ros2-peer-camera",
                    daemon=True,
                )
            )
        for thread in self._threads:
            thread.start()

    def _on_twist(self, twist: Any) -> None:
        now = time.monotonic()
        self.twists.append(ReceivedTwist(now, twist.linear.x, twist.linear.y, twist.angular.z))
        self._last_twist = now
        with self.lock:
            self.base.set_velocity(twist.linear.x, twist.angular.z, twist.linear.y)

    def _run_base(self, period: float) -> None:
        while not self._stop.wait(period):
            now = time.monotonic()
            with self.lock:
                if now - self._last_twist > CMD_VEL_TIMEOUT:
                    self.base.stop()  # the controller's cmd_vel timeout
                else:  # keep the sim base's own watchdog fed while the Twist holds
                    linear, lateral, angular = self.base.command
                    self.base.set_velocity(linear, angular, lateral)
                pose = self.base.pose()
                linear, lateral, angular = self.base.measured_velocity
            wall = time.time()
            local = relative(self._origin, pose)
            if not self.silent_odom:
                self._odom.write(self._odometry(local, (linear, lateral, angular), wall))
            if not self.silent_tf:
                self._tf.write(self._transforms(local, wall))

    def _odometry(self, local: Pose2D, velocity: tuple[float, float, float], wall: float) -> Any:
        frames = self.settings.frames
        message = self.types.new("nav_msgs/msg/Odometry", child_frame_id=frames["base"])
        fill_stamp(message.header, wall, frames["odom"])
        message.pose.pose.position.x, message.pose.pose.position.y = local.x, local.y
        quaternion_z(local.yaw, message.pose.pose.orientation)
        message.twist.twist.linear.x, message.twist.twist.linear.y = velocity[0], velocity[1]
        message.twist.twist.angular.z = velocity[2]
        return message

    def _transforms(self, local: Pose2D, wall: float) -> Any:
        frames = self.settings.frames
        pairs = [(frames["odom"], frames["base"], local)]
        if self.publish_map_to_odom:
            pairs.append((frames["map"], frames["odom"], self._origin))
        transforms = []
        for parent, child, pose in pairs:
            t = self.types.new("geometry_msgs/msg/TransformStamped", child_frame_id=child)
            fill_stamp(t.header, wall, parent)
            t.transform.translation.x, t.transform.translation.y = pose.x, pose.y
            quaternion_z(pose.yaw, t.transform.rotation)
            transforms.append(t)
        return self.types.new("tf2_msgs/msg/TFMessage", transforms=transforms)

    def _run_camera(self, period: float) -> None:
        frame_id = "camera_color_optical_frame"
        while not self._stop.wait(period):
            if self.silent_images:
                continue
            with self.lock:
                frame = self.camera.capture()
            wall = time.time()
            self._colour.write(colour_message(self.types, frame.rgb, wall, frame_id))
            self._depth.write(depth_message(self.types, frame.depth, wall, frame_id))
            self._info.write(camera_info_message(self.types, frame, wall, frame_id))

    def close(self) -> None:
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=2.0)
        self._endpoints.close()


def relative(origin: Pose2D, pose: Pose2D) -> Pose2D:
    """`pose` in the frame of `origin` (the odometry frame the robot started in)."""
    c, s = math.cos(origin.yaw), math.sin(origin.yaw)
    dx, dy = pose.x - origin.x, pose.y - origin.y
    return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap_angle(pose.yaw - origin.yaw))
