"""A ROS 2 robot over plain DDS (cyclonedds, no rclpy): geometry_msgs/Twist out on cmd_vel,
nav_msgs/Odometry and tf in; realsense-ros colour, aligned depth and CameraInfo in.

Safety (measured in docs/ros2.md):
- Twist goes out at a fixed rate (default 20 Hz) through the shared ramp, zeros included,
  so a base controller's cmd_vel timeout never fires while the executive is alive;
- executive hangs: the ramp's watchdog zeroes the target after `command_timeout`, the stream
  ramps down and keeps sending zeros;
- process dies: the stream ends; ROS base controllers stop after their own cmd_vel timeout
  (diff_drive_controller's `cmd_vel_timeout`, 0.5 s by default), which we cannot shorten;
- stale odometry (none for `odom_timeout`): motion refused, zeros sent, health not ok;
- nobody subscribed to cmd_vel: health reports the fault, since every command would be lost;
- `close()` halts, sends zero Twist and deletes the DDS entities.

Pose: with `map -> odom` on tf (AMCL, slam_toolbox) the map pose is that transform composed
with odometry; without it, the profile's `map_from_odom` composed with odometry.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nava3_bt.drivers.base import ODOM_ORIGIN, BaseHealth
from nava3_bt.drivers.camera import Camera, RGBDFrame
from nava3_bt.drivers.command_stream import CommandStream
from nava3_bt.drivers.motion_limits import BaseLimits, BodyVelocity
from nava3_bt.drivers.ramped_base import RampedBase
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D
from nava3_bt.ros2.settings import Ros2Settings

if TYPE_CHECKING:
    from nava3_bt.drivers.robot_profile import RobotProfile

TWIST = "geometry_msgs/msg/Twist"
ODOMETRY = "nav_msgs/msg/Odometry"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
ZERO_REPEATS = 3  # zero Twists sent on close: one may be lost on a best-effort cmd_vel


def _ros2() -> tuple[Any, Any]:
    """The message types and DDS helpers; a missing extra is one line, not a traceback."""
    try:
        from nava3_bt.ros2 import dds
        from nava3_bt.ros2.messages import message_types
    except ImportError as error:
        raise UserError(
            f"the ros2 driver needs cyclonedds and rosbags ({error}): pip install .[ros2]"
        ) from None
    return dds, message_types


def yaw_of(q: Any) -> float:
    """Yaw of a geometry_msgs/Quaternion (rotation about z)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def stamp_seconds(stamp: Any) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def settings_of(profile: RobotProfile) -> Ros2Settings:
    return profile.ros2 or Ros2Settings()


class Ros2Base(RampedBase):
    """A ROS 2 mobile base: whatever subscribes to cmd_vel and publishes odometry."""

    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        return {
            **super().profile_keywords(profile),
            "settings": settings_of(profile),
            "odom_origin": profile.map_from_odom,
            "holonomic": profile.kinematics == "holonomic",
        }

    def __init__(
        self,
        *,
        name: str = "ros2",
        settings: Ros2Settings | None = None,
        limits: BaseLimits | None = None,
        odom_origin: Pose2D = ODOM_ORIGIN,
        holonomic: bool = False,
    ) -> None:
        dds, message_types = _ros2()
        self.name = name
        self.settings = settings = settings or Ros2Settings()
        self.limits = limits or BaseLimits()
        if not holonomic:
            self.limits = BaseLimits(**{**vars(self.limits), "max_lateral": 0.0})
        self.odom_origin = odom_origin
        self._dds = dds
        self._types = message_types(settings.distro)
        self._init_ramp(self.limits, settings.command_timeout)
        self._odom: Pose2D | None = None
        self._odom_time = -math.inf
        self._map_from_odom: Pose2D | None = None
        self._error_text = ""
        self.sent: deque[tuple[float, BodyVelocity]] = deque(maxlen=4096)  # for recorders
        self._endpoints = dds.TopicEndpoints(settings.domain_id, settings.network_interface)
        try:
            self._cmd_vel = self._endpoints.writer(settings.topic("cmd_vel"), self._types[TWIST])
            self._endpoints.reader(settings.topic("odom"), self._types[ODOMETRY], self._on_odom)
            self._endpoints.reader(settings.topic("tf"), self._types[TF_MESSAGE], self._on_tf)
        except BaseException:
            self._endpoints.close()
            raise
        self._stream = CommandStream(
            name=f"{name}-cmd-vel",
            period=1.0 / settings.command_rate_hz,
            send=self._stream_tick,
            on_error=self._error,
        )
        self._stream.start()

    # -- Base seam -------------------------------------------------------------------------
    def pose(self) -> Pose2D:
        with self._lock:
            odom, map_from_odom = self._odom, self._map_from_odom
        origin = map_from_odom or self.odom_origin
        return origin if odom is None else origin.compose(odom)

    @property
    def localised_by_tf(self) -> bool:
        """True once `map -> odom` arrived on tf (the pose is then the localiser's)."""
        with self._lock:
            return self._map_from_odom is not None

    def health(self) -> BaseHealth:
        with self._lock:
            quiet, error_text = time.monotonic() - self._odom_time, self._error_text
        faults = []
        topic = self.settings.topic("cmd_vel").name
        if self._dds.matched_subscribers(self._cmd_vel) == 0:
            faults.append(f"no subscriber on {topic}")
        if error_text:
            faults.append(f"{topic}: {error_text}")
        stale = quiet > self.settings.odom_timeout
        odom_topic = self.settings.topic("odom").name
        if stale:
            message = (
                f"no {odom_topic} for {quiet:.1f} s"
                if math.isfinite(quiet)
                else f"no {odom_topic} yet"
            )
        else:
            message = ", ".join(faults)
        return BaseHealth(stale=stale, faults=tuple(faults), message=message)

    def _last_word(self) -> None:
        try:
            for _ in range(ZERO_REPEATS):
                self._publish(BodyVelocity(), time.monotonic())
        except Exception as error:  # DDS trouble must not keep the entities alive
            self._error(error)

    def _release(self) -> None:
        self._endpoints.close()

    # -- ROS 2 specifics -------------------------------------------------------------------
    def _on_odom(self, message: Any) -> None:
        pose = message.pose.pose
        local = Pose2D(pose.position.x, pose.position.y, yaw_of(pose.orientation))
        with self._lock:
            self._odom = local
            self._odom_time = time.monotonic()

    def _on_tf(self, message: Any) -> None:
        frames = self.settings.frames
        for transform in message.transforms:
            if (
                transform.header.frame_id == frames["map"]
                and transform.child_frame_id == frames["odom"]
            ):
                t = transform.transform
                with self._lock:
                    self._map_from_odom = Pose2D(
                        t.translation.x, t.translation.y, yaw_of(t.rotation)
                    )

    def _stream_tick(self, now: float) -> None:
        with self._lock:
            if now - self._odom_time > self.settings.odom_timeout:
                self._ramp.halt()  # we cannot see the robot: do not move it
            velocity = self._ramp.advance(now)
        self._publish(velocity, now)

    def _publish(self, velocity: BodyVelocity, now: float) -> None:
        twist = self._types.new(TWIST)
        twist.linear.x, twist.linear.y, twist.angular.z = (
            velocity.linear,
            velocity.lateral,
            velocity.angular,
        )
        self._cmd_vel.write(twist)
        self.sent.append((now, velocity))
        with self._lock:
            self._error_text = ""

    def _error(self, error: Exception) -> None:
        with self._lock:
            self._error_text = str(error) or type(error).__name__


@dataclass(frozen=True)
class _Image:
    stamp: float
    message: Any


def decode_colour(message: Any) -> np.ndarray:
    """sensor_msgs/Image rgb8/bgr8/rgba8/bgra8 as an RGB uint8 array."""
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4}.get(message.encoding)
    if channels is None:
        raise ValueError(f"colour encoding {message.encoding!r} is not rgb8/bgr8/rgba8/bgra8")
    rows = np.frombuffer(message.data, np.uint8).reshape(message.height, message.step)
    pixels = rows[:, : message.width * channels].reshape(message.height, message.width, channels)
    rgb = pixels[..., :3] if message.encoding.startswith("rgb") else pixels[..., 2::-1]
    return np.ascontiguousarray(rgb)


def decode_depth(message: Any) -> np.ndarray:
    """Aligned depth, 16UC1 (mm, realsense-ros) or 32FC1 (m), as float32 metres, NaN = none."""
    if message.encoding in ("16UC1", "mono16"):
        dtype, scale = np.dtype("<u2"), np.float32(0.001)
    elif message.encoding == "32FC1":
        dtype, scale = np.dtype("<f4"), np.float32(1.0)
    else:
        raise ValueError(f"depth encoding {message.encoding!r} is not 16UC1 or 32FC1")
    if message.is_bigendian:
        dtype = dtype.newbyteorder(">")
    rows = np.frombuffer(message.data, np.uint8).reshape(message.height, message.step)
    raw = rows[:, : message.width * dtype.itemsize].copy().view(dtype)
    metres = raw.astype(np.float32) * scale
    metres[~np.isfinite(metres) | (metres <= 0.0)] = np.nan  # 0 = no data, as RealSense says
    return metres


class Ros2Camera(Camera):
    """realsense-ros's colour and aligned depth, paired by stamp, intrinsics from CameraInfo.

    `capture()` returns the first pair whose colour frame was taken after the call (the view
    must show where the robot is now, not where it was a frame ago).
    """

    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        return {
            "name": f"{profile.name}-camera",
            "mount": profile.camera.mount,
            "settings": settings_of(profile),
        }

    def __init__(
        self, *, name: str = "ros2-camera", mount: CameraMount, settings: Ros2Settings | None = None
    ) -> None:
        dds, message_types = _ros2()
        self.name = name
        self.mount = mount
        self.settings = settings = settings or Ros2Settings()
        types = message_types(settings.distro)
        self._base_from_camera = mount.base_from_camera()
        self._cond = threading.Condition()
        self._colour: deque[_Image] = deque(maxlen=8)
        self._depth: deque[_Image] = deque(maxlen=8)
        self._info: Any = None
        self._last_image = -math.inf
        self.pairing_seconds: deque[float] = deque(maxlen=1024)  # the benchmark reads these
        self._closed = False
        self._endpoints = dds.TopicEndpoints(settings.domain_id, settings.network_interface)
        try:
            for role, store in (("color", self._colour), ("depth", self._depth)):
                self._endpoints.reader(
                    settings.topic(role), types[IMAGE], lambda m, s=store: self._on_image(s, m)
                )
            self._endpoints.reader(settings.topic("camera_info"), types[CAMERA_INFO], self._on_info)
        except BaseException:
            self._endpoints.close()
            raise

    def _on_image(self, store: deque[_Image], message: Any) -> None:
        with self._cond:
            store.append(_Image(stamp_seconds(message.header.stamp), message))
            self._last_image = time.monotonic()
            self._cond.notify_all()

    def _on_info(self, message: Any) -> None:
        with self._cond:
            self._info = message
            self._cond.notify_all()

    @property
    def intrinsics(self) -> CameraIntrinsics:
        with self._cond:
            if not self._cond.wait_for(lambda: self._info is not None, self.settings.image_timeout):
                raise TimeoutError(f"{self.name}: no {self.settings.topic('camera_info').name}")
            info = self._info
        k = info.k
        return CameraIntrinsics(int(info.width), int(info.height), k[0], k[4], k[2], k[5])

    def image_age(self) -> float:
        """Seconds since the last image arrived (stale images: the caller decides)."""
        with self._cond:
            return time.monotonic() - self._last_image

    def _pair_after(self, since: float) -> tuple[_Image, _Image] | None:
        tolerance = self.settings.pairing_tolerance
        for colour in reversed(self._colour):
            if colour.stamp < since:
                break
            depth = min(self._depth, key=lambda d: abs(d.stamp - colour.stamp), default=None)
            if depth is not None and abs(depth.stamp - colour.stamp) <= tolerance:
                return colour, depth
        return None

    def capture(self) -> RGBDFrame:
        since = time.time()  # stamps are epoch time, as ROS's are
        with self._cond:
            if not self._cond.wait_for(
                lambda: self._pair_after(since) is not None, self.settings.image_timeout
            ):
                raise TimeoutError(
                    f"{self.name}: no colour/depth pair within {self.settings.image_timeout:g} s"
                )
            began = time.perf_counter()
            colour, depth = self._pair_after(since)
        intrinsics = self.intrinsics
        frame = RGBDFrame(
            rgb=decode_colour(colour.message),
            depth=decode_depth(depth.message),
            intrinsics=intrinsics,
            base_from_camera=self._base_from_camera,
            timestamp=colour.stamp,
        )
        self.pairing_seconds.append(time.perf_counter() - began)
        return frame

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._endpoints.close()
