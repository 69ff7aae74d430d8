"""The `ros2:` section of a robot profile: domain, topic names, QoS and frame ids, with the
defaults a stock ROS 2 robot uses (a diff-drive controller on /cmd_vel and /odom, AMCL or
slam_toolbox on /tf, realsense-ros 4.x under /camera/camera). Checked when the profile
loads, before anything opens, so a name ROS would reject never reaches the network.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from typing import Any

from nava3_bt.yaml_document import DocumentProblem, Section, choice, flag, positive, text

DISTROS = ("humble", "jazzy")  # rosbags carries both; our types' fields are the same in each
DEFAULT_DISTRO = "humble"
# DDS maps a domain id to UDP ports; 232 is the last id whose ports fit (ROS 2 docs).
MAX_DOMAIN_ID = 232
RELIABILITY = ("reliable", "best_effort")
DURABILITY = ("volatile", "transient_local")
_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True)
class QosSettings:
    """The QoS parts ROS 2 exposes for a topic; ROS's defaults (reliable, volatile, depth 10)."""

    reliability: str = "reliable"
    durability: str = "volatile"
    depth: int = 10


SENSOR_DATA = QosSettings(reliability="best_effort", depth=5)  # rclcpp's SensorDataQoS
MAP_QOS = QosSettings(durability="transient_local", depth=1)  # what map_server offers
TF_QOS = QosSettings(depth=100)


@dataclass(frozen=True)
class TopicSettings:
    name: str
    qos: QosSettings = field(default_factory=QosSettings)


DEFAULT_TOPICS = {
    "cmd_vel": TopicSettings("/cmd_vel"),
    "odom": TopicSettings("/odom"),
    "tf": TopicSettings("/tf", TF_QOS),
    "color": TopicSettings("/camera/camera/color/image_raw", SENSOR_DATA),
    "depth": TopicSettings("/camera/camera/aligned_depth_to_color/image_raw", SENSOR_DATA),
    "camera_info": TopicSettings("/camera/camera/color/camera_info", SENSOR_DATA),
    "map": TopicSettings("/map", MAP_QOS),
}
DEFAULT_FRAMES = {"map": "map", "odom": "odom", "base": "base_link"}


@dataclass(frozen=True)
class Ros2Settings:
    """Everything the ros2 driver, peer and mission publisher need to find each other."""

    distro: str = DEFAULT_DISTRO
    domain_id: int = 0
    network_interface: str | None = None
    command_rate_hz: float = 20.0
    command_timeout: float = 0.5
    odom_timeout: float = 0.5
    image_timeout: float = 1.0
    pairing_tolerance: float = 0.02  # s between colour and depth stamps of one frame
    topics: dict[str, TopicSettings] = field(default_factory=lambda: dict(DEFAULT_TOPICS))
    frames: dict[str, str] = field(default_factory=lambda: dict(DEFAULT_FRAMES))
    publish: bool = False  # the mission's path, markers, views and status (docs/ros2.md)

    def topic(self, role: str) -> TopicSettings:
        return self.topics[role]

    def with_domain(self, domain_id: int, network_interface: str | None) -> Ros2Settings:
        return replace(self, domain_id=domain_id, network_interface=network_interface)


def check_topic_name(name: Any, path: str) -> str:
    """A fully qualified ROS 2 topic name, by the rules rcl's validator applies."""
    if not isinstance(name, str) or not name:
        raise DocumentProblem(path, f"expected a topic name, got {name!r}")
    if not name.startswith("/"):
        raise DocumentProblem(
            path, f"topic {name!r} must be absolute (start with '/'): no node namespace here"
        )
    if name != "/" and name.endswith("/"):
        raise DocumentProblem(path, f"topic {name!r} must not end with '/'")
    for token in name[1:].split("/"):
        if not _TOKEN.fullmatch(token):
            raise DocumentProblem(
                path,
                f"topic {name!r}: {token!r} is not a valid name token (letters, digits and '_',"
                " not starting with a digit, no empty '//')",
            )
    return name


def dds_topic_name(name: str) -> str:
    """ROS 2 topic `/cmd_vel` is DDS topic `rt/cmd_vel` (rmw's "rt" prefix for topics)."""
    return "rt" + name


def _domain_id(value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_DOMAIN_ID:
        raise DocumentProblem(path, f"expected a domain id 0..{MAX_DOMAIN_ID}, got {value!r}")
    return value


def _depth(value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise DocumentProblem(path, f"expected a positive queue depth, got {value!r}")
    return value


def _qos(default: QosSettings):
    def convert(value: Any, path: str) -> QosSettings:
        section = Section(value, path)
        qos = QosSettings(
            reliability=section.get("reliability", choice(RELIABILITY), default.reliability),
            durability=section.get("durability", choice(DURABILITY), default.durability),
            depth=section.get("depth", _depth, default.depth),
        )
        section.done()
        return qos

    return convert


def _topic(default: TopicSettings):
    def convert(value: Any, path: str) -> TopicSettings:
        if isinstance(value, str):  # the short form: just the name
            return TopicSettings(check_topic_name(value, path), default.qos)
        section = Section(value, path)
        topic = TopicSettings(
            name=section.get("name", check_topic_name, default.name),
            qos=section.get("qos", _qos(default.qos), default.qos),
        )
        section.done()
        return topic

    return convert


def _topics(value: Any, path: str) -> dict[str, TopicSettings]:
    section = Section(value, path)
    topics = {
        role: section.get(role, _topic(default), default)
        for role, default in DEFAULT_TOPICS.items()
    }
    section.done()
    return topics


def _frame_id(value: Any, path: str) -> str:
    frame = text(value, path)
    if not _TOKEN.fullmatch(frame.lstrip("/")):
        raise DocumentProblem(path, f"frame id {frame!r}: letters, digits and '_' only")
    return frame.lstrip("/")  # tf2 rejects a leading '/'


def _frames(value: Any, path: str) -> dict[str, str]:
    section = Section(value, path)
    frames = {
        role: section.get(role, _frame_id, default) for role, default in DEFAULT_FRAMES.items()
    }
    section.done()
    return frames


def parse_ros2_section(value: Any, path: str) -> Ros2Settings:
    """The profile's `ros2:` mapping as Ros2Settings (DocumentProblem names the bad key)."""
    section = Section(value, path)
    d = Ros2Settings()
    settings = Ros2Settings(
        distro=section.get("distro", choice(DISTROS), d.distro),
        domain_id=section.get("domain_id", _domain_id, d.domain_id),
        network_interface=section.get("network_interface", text, d.network_interface),
        command_rate_hz=section.get("command_rate_hz", positive, d.command_rate_hz),
        command_timeout=section.get("command_timeout", positive, d.command_timeout),
        odom_timeout=section.get("odom_timeout", positive, d.odom_timeout),
        image_timeout=section.get("image_timeout", positive, d.image_timeout),
        pairing_tolerance=section.get("pairing_tolerance", positive, d.pairing_tolerance),
        topics=section.get("topics", _topics, d.topics),
        frames=section.get("frames", _frames, d.frames),
        publish=section.get("publish", flag, d.publish),
    )
    section.done()
    return settings
