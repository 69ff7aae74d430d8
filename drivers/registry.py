"""Driver registry: a profile's `driver` name to the class that serves it (python-can's
BACKENDS pattern: modules import lazily, so a missing optional SDK only matters when used)."""

from __future__ import annotations

import importlib
from typing import Any

from nava3_bt.drivers.base import Base
from nava3_bt.drivers.camera import Camera
from nava3_bt.drivers.robot_profile import RobotProfile
from nava3_bt.errors import UserError

BASE_DRIVERS: dict[str, tuple[str, str]] = {
    "realman-can": ("nava3_bt.drivers.realman_can", "RealManCanBase"),
    "realman-tcp": ("nava3_bt.drivers.realman_tcp", "RealManTcpBase"),
    "go2": ("nava3_bt.drivers.go2", "Go2Base"),
}
CAMERA_DRIVERS: dict[str, tuple[str, str]] = {
    "realsense": ("nava3_bt.drivers.realsense", "RealSenseCamera"),
}


def _driver_class(table: dict[str, tuple[str, str]], name: str, what: str) -> type:
    if name not in table:
        raise UserError(f"no {what} driver {name!r}: registered are {', '.join(sorted(table))}")
    module, cls = table[name]
    return getattr(importlib.import_module(module), cls)


def base_keywords(profile: RobotProfile) -> dict[str, Any]:
    """The driver's keyword arguments from the profile (`open_base` overrides may replace them)."""
    keywords: dict[str, Any] = {"name": profile.name, "limits": profile.limits}
    if profile.driver == "realman-can":
        keywords.update(
            track_width=profile.track_width,
            odom_origin=profile.map_from_odom,
            bus_config=dict(profile.can),
        )
    elif profile.driver == "realman-tcp":
        keywords.update(profile.tcp)
    elif profile.driver == "go2":
        keywords.update(odom_origin=profile.map_from_odom, **profile.dds)
    return keywords


def open_base(profile: RobotProfile, **overrides: Any) -> Base:
    """Open the base the profile names; `overrides` replace profile keywords (tests, sim peers)."""
    if profile.driver == "sim":
        raise UserError("the 'sim' base is built by the simulator: use nava3 run --world ...")
    cls = _driver_class(BASE_DRIVERS, profile.driver, "base")
    return cls(**{**base_keywords(profile), **overrides})


def open_camera(profile: RobotProfile, **overrides: Any) -> Camera:
    camera = profile.camera
    if camera.driver == "sim":
        raise UserError("the 'sim' camera is built by the simulator: use nava3 run --world ...")
    cls = _driver_class(CAMERA_DRIVERS, camera.driver, "camera")
    keywords: dict[str, Any] = {
        "name": f"{profile.name}-camera",
        "mount": camera.mount,
        "serial": camera.serial,
        "width": camera.width,
        "height": camera.height,
        "fps": camera.fps,
    }
    return cls(**{**keywords, **overrides})
