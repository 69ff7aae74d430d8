"""Driver registry: a profile's `driver` name to the class that serves it (python-can's
BACKENDS pattern: modules import lazily, so a missing optional SDK only matters when used).

Each driver class builds itself from a profile (`from_profile`), so adding a driver is its
module plus one line here.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from nava3_bt.errors import UserError

if TYPE_CHECKING:
    from nava3_bt.drivers.base import Base
    from nava3_bt.drivers.camera import Camera
    from nava3_bt.drivers.robot_profile import RobotProfile

# The simulator builds its own base and camera; "sim" is a valid profile driver for both.
SIM = "sim"
BASE_DRIVERS: dict[str, tuple[str, str]] = {
    "realman-can": ("nava3_bt.drivers.realman_can", "RealManCanBase"),
    "realman-tcp": ("nava3_bt.drivers.realman_tcp", "RealManTcpBase"),
    "go2": ("nava3_bt.drivers.go2", "Go2Base"),
    "ros2": ("nava3_bt.drivers.ros2", "Ros2Base"),
}
CAMERA_DRIVERS: dict[str, tuple[str, str]] = {
    "realsense": ("nava3_bt.drivers.realsense", "RealSenseCamera"),
    "ros2": ("nava3_bt.drivers.ros2", "Ros2Camera"),
}


def driver_class(table: dict[str, tuple[str, str]], name: str, what: str) -> type:
    if name == SIM:
        raise UserError(f"the 'sim' {what} is built by the simulator: use nava3 run --world ...")
    if name not in table:
        raise UserError(f"no {what} driver {name!r}: registered are {', '.join(sorted(table))}")
    module, cls = table[name]
    return getattr(importlib.import_module(module), cls)


def open_base(profile: RobotProfile, **overrides: Any) -> Base:
    """Open the base the profile names; `overrides` replace profile keywords (tests, sim peers)."""
    return driver_class(BASE_DRIVERS, profile.driver, "base").from_profile(profile, **overrides)


def open_camera(profile: RobotProfile, **overrides: Any) -> Camera:
    cls = driver_class(CAMERA_DRIVERS, profile.camera.driver, "camera")
    return cls.from_profile(profile, **overrides)
