"""`nava3 robots`: the robot profiles, or a check of one profile file."""

from __future__ import annotations

import argparse
import math

from nava3_bt.drivers.robot_profile import RobotProfile, builtin_robot_names, load_profile
from nava3_bt.ros2.settings import Ros2Settings


def add_robots_command(subparsers: argparse._SubParsersAction) -> None:
    robots = subparsers.add_parser(
        "robots",
        help="list the robot profiles (driver, limits, camera) or check a profile file",
        description="List the built-in robot profiles, or load and check the given ones (names or"
        " .yaml paths) and print what they say. A profile that does not check exits with status 2"
        " and one line naming the file, line and key. Format: docs/robots.md.",
    )
    robots.add_argument("profiles", nargs="*", metavar="PROFILE", help="names or .yaml paths")
    robots.set_defaults(handler=robots_command)


def robots_command(args: argparse.Namespace) -> int:
    names = args.profiles or builtin_robot_names()
    profiles = [load_profile(name) for name in names]  # all checked before anything prints
    for profile in profiles:
        print(describe(profile))
    return 0


def describe(profile: RobotProfile) -> str:
    lim = profile.limits
    connection = {
        "realman-can": f"CAN {profile.can or 'python-can config'}, track {profile.track_width} m",
        "realman-tcp": f"TCP {profile.tcp.get('host', '?')}:{profile.tcp.get('port', '?')}",
        "go2": f"DDS domain {profile.dds.get('domain_id', 0)} on {profile.dds.get('network_interface', 'auto')}",
        "ros2": _ros2_connection(profile),
        "sim": "simulator",
    }[profile.driver]
    mount = profile.camera.mount
    origin = profile.map_from_odom
    return (
        f"{profile.name}: {profile.description}\n"
        f"  driver {profile.driver} ({connection}); {profile.kinematics}, radius {profile.footprint_radius} m\n"
        f"  limits {lim.max_linear} m/s, {lim.max_lateral} m/s lateral, {lim.max_angular} rad/s;"
        f" accel {lim.max_linear_accel} m/s^2, {lim.max_angular_accel} rad/s^2\n"
        f"  camera {profile.camera.driver} {profile.camera.width}x{profile.camera.height}@{profile.camera.fps}"
        f" at ({mount.x}, {mount.y}, {mount.height}) m, pitch {mount.pitch_deg} deg\n"
        f"  odometry origin in the map ({origin.x}, {origin.y}, {math.degrees(origin.yaw):g} deg)\n"
        f"  from {profile.source}"
    )


def _ros2_connection(profile: RobotProfile) -> str:
    if profile.driver != "ros2":
        return ""
    ros2 = profile.ros2 or Ros2Settings()
    return (
        f"ROS 2 {ros2.distro} over DDS, domain {ros2.domain_id} on {ros2.network_interface or 'auto'},"
        f" {ros2.topic('cmd_vel').name} at {ros2.command_rate_hz:g} Hz, {ros2.topic('odom').name}"
    )
