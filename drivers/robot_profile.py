"""Robot profiles: which driver, its limits, footprint, camera and connection, in one YAML file.

Built-in profiles live in drivers/robots/; `nava3 robots` lists them. A profile is checked
completely at start-up, before any driver opens, so a mistake never moves the robot.
Format: docs/robots.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from nava3_bt.drivers import registry
from nava3_bt.drivers.base import ODOM_ORIGIN
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D
from nava3_bt.limits import MAX_CAMERA_SIDE_PX
from nava3_bt.navigation.localisation import LOCALISERS
from nava3_bt.ros2.settings import Ros2Settings, parse_ros2_section
from nava3_bt.yaml_document import (
    DocumentProblem,
    Section,
    choice,
    flag,
    located_problems,
    non_negative,
    number,
    numbers,
    positive,
    read_document,
    text,
)

BASE_DRIVERS = (registry.SIM, *registry.BASE_DRIVERS)
CAMERA_DRIVERS = (registry.SIM, *registry.CAMERA_DRIVERS)
KINEMATICS = ("unicycle", "holonomic")
PROFILE_PACKAGE = "nava3_bt.drivers"
PROFILE_DIR = "robots"


class ProfileError(UserError):
    """A robot profile that cannot be used: names the file, line, key and problem."""


@dataclass(frozen=True)
class CameraProfile:
    driver: str = "sim"
    serial: str | None = None
    width: int = 640
    height: int = 480
    fps: int = 30
    mount: CameraMount = field(default_factory=lambda: CameraMount(height=1.0, pitch_deg=10.0))

    def nominal_intrinsics(self) -> CameraIntrinsics:
        """What the simulator renders with; a real camera reports its own."""
        d435i = CameraIntrinsics.d435i_color_640x480()
        sx, sy = self.width / d435i.width, self.height / d435i.height
        return CameraIntrinsics(
            self.width, self.height, d435i.fx * sx, d435i.fy * sy, d435i.cx * sx, d435i.cy * sy
        )


@dataclass(frozen=True)
class NavigationProfile:
    """How the executive localises and sees obstacles on this robot (docs/navigation.md)."""

    localiser: str = "depth-scan"  # odometry | base | depth-scan
    live_sensing: bool = True  # stream decimated depth into the obstacle layer while driving
    sensing_period: float = 0.2  # s between streamed frames
    layer_decay: float = 12.0  # s a mark lasts unseen


@dataclass(frozen=True)
class RobotProfile:
    name: str
    driver: str
    description: str
    kinematics: str
    footprint_radius: float
    height: float
    limits: BaseLimits
    camera: CameraProfile
    map_from_odom: Pose2D = ODOM_ORIGIN
    track_width: float | None = None  # realman-can
    can: dict[str, Any] = field(default_factory=dict)  # python-can Bus keywords
    tcp: dict[str, Any] = field(default_factory=dict)  # host, port
    dds: dict[str, Any] = field(default_factory=dict)  # domain_id, network_interface
    ros2: Ros2Settings | None = None  # the ros2 driver: domain, topics, QoS, frames
    navigation: NavigationProfile = field(default_factory=NavigationProfile)
    source: str = ""


def profile_path(name_or_path: str) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        return candidate
    builtin = resources.files(PROFILE_PACKAGE) / PROFILE_DIR / f"{name_or_path}.yaml"
    if builtin.is_file():
        return Path(str(builtin))
    raise ProfileError(
        f"unknown robot {name_or_path!r}: built-in robots are {', '.join(builtin_robot_names())},"
        " or give a profile .yaml path"
    )


def builtin_robot_names() -> list[str]:
    folder = resources.files(PROFILE_PACKAGE) / PROFILE_DIR
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_profile(name_or_path: str) -> RobotProfile:
    path = profile_path(name_or_path)
    data, lines = read_document(path, "robot profile", ProfileError)
    with located_problems(path, lines, ProfileError):
        return _parse(Section(data, ""), str(path))


def _limits(value: Any, path: str) -> BaseLimits:
    section = Section(value, path)
    defaults = BaseLimits()
    limits = BaseLimits(
        **{key: section.get(key, non_negative, getattr(defaults, key)) for key in vars(defaults)}
    )
    section.done()
    return limits


def _mount(value: Any, path: str) -> CameraMount:
    section = Section(value, path)
    mount = CameraMount(
        x=section.get("x", number, 0.0),
        y=section.get("y", number, 0.0),
        height=section.get("height", positive),
        pitch_deg=section.get("pitch_deg", number, 0.0),
        yaw_deg=section.get("yaw_deg", number, 0.0),
    )
    section.done()
    return mount


def _count(value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise DocumentProblem(path, f"expected a positive whole number, got {value!r}")
    return value


def _pixels(value: Any, path: str) -> int:
    """A camera side in pixels: larger images than this only exhaust memory in the renderer."""
    count = _count(value, path)
    if count > MAX_CAMERA_SIDE_PX:
        raise DocumentProblem(path, f"at most {MAX_CAMERA_SIDE_PX} pixels a side, got {count}")
    return count


def _camera(value: Any, path: str) -> CameraProfile:
    section = Section(value, path)
    camera = CameraProfile(
        driver=section.get("driver", choice(CAMERA_DRIVERS)),
        serial=section.get("serial", lambda v, p: str(v), None),
        width=section.get("width", _pixels, 640),
        height=section.get("height", _pixels, 480),
        fps=section.get("fps", _count, 30),
        mount=section.get("mount", _mount),
    )
    section.done()
    return camera


def _pose(value: Any, path: str) -> Pose2D:
    x, y, yaw_deg = numbers(3)(value, path)
    return Pose2D(x, y, math.radians(yaw_deg))


def _within(low: float, high: float):
    def convert(value: Any, path: str) -> float:
        checked = number(value, path)
        if not low <= checked <= high:
            raise DocumentProblem(path, f"must be between {low:g} and {high:g}, got {value!r}")
        return checked

    return convert


def _navigation(value: Any, path: str) -> NavigationProfile:
    section = Section(value, path)
    navigation = NavigationProfile(
        localiser=section.get("localiser", choice(LOCALISERS), "depth-scan"),
        live_sensing=section.get("live_sensing", flag, True),
        sensing_period=section.get("sensing_period", _within(0.05, 2.0), 0.2),
        layer_decay=section.get("layer_decay", _within(0.5, 120.0), 12.0),
    )
    section.done()
    return navigation


def _mapping(value: Any, path: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise DocumentProblem(path, f"expected a mapping, got {value!r}")
    return dict(value)


def _parse(top: Section, source: str) -> RobotProfile:
    driver = top.get("driver", choice(BASE_DRIVERS))
    profile = RobotProfile(
        name=top.get("name", text),
        driver=driver,
        description=top.get("description", text, ""),
        kinematics=top.get("kinematics", choice(KINEMATICS)),
        footprint_radius=top.get("footprint_radius", positive),
        height=top.get("height", positive, 1.2),
        limits=top.get("limits", _limits),
        camera=top.get("camera", _camera),
        map_from_odom=top.get("map_from_odom", _pose, ODOM_ORIGIN),
        track_width=top.get("track_width", positive, None),
        can=top.get("can", _mapping, {}),
        tcp=top.get("tcp", _connection({"host": str, "port": int}), {}),
        dds=top.get("dds", _connection({"domain_id": int, "network_interface": str}), {}),
        ros2=top.get("ros2", parse_ros2_section, None),
        navigation=top.get("navigation", _navigation, NavigationProfile()),
        source=source,
    )
    top.done()
    _check_driver_needs(profile)
    return profile


def _connection(fields: dict[str, type]):
    def convert(value: Any, path: str) -> dict[str, Any]:
        section = Section(value, path)
        out = {}
        for key, kind in fields.items():
            item = section.get(key, lambda v, p, kind=kind: _typed(v, p, kind), None)
            if item is not None:
                out[key] = item
        section.done()
        return out

    return convert


def _typed(value: Any, path: str, kind: type) -> Any:
    if isinstance(value, bool) or not isinstance(value, kind):
        raise DocumentProblem(path, f"expected {kind.__name__}, got {value!r}")
    return value


def _check_driver_needs(profile: RobotProfile) -> None:
    if profile.driver == "realman-can" and profile.track_width is None:
        raise DocumentProblem("track_width", "the realman-can driver needs track_width (m)")
    if profile.driver in ("realman-can", "realman-tcp") and profile.kinematics != "unicycle":
        raise DocumentProblem("kinematics", f"the {profile.driver} driver drives a unicycle base")
    if profile.kinematics == "unicycle" and profile.limits.max_lateral > 0.0:
        raise DocumentProblem("limits.max_lateral", "a unicycle base cannot move sideways: use 0")
    lim = profile.limits
    if min(lim.max_linear, lim.max_angular, lim.max_linear_accel, lim.max_angular_accel) <= 0.0:
        raise DocumentProblem("limits", "linear and angular speed and acceleration must be > 0")
