"""`nava3 map build --from-topic /map`: one nav_msgs/OccupancyGrid received from a ROS 2 topic
(as map_server or slam_toolbox publish it: reliable, transient local, so a map published long
before we subscribe still arrives) and turned into our occupancy grid.
"""

from __future__ import annotations

import contextlib
import math
import time
from typing import Any

import numpy as np

from nava3_bt.errors import MapError, UserError
from nava3_bt.limits import MAX_MAP_PIXELS
from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridFrame, OccupancyGrid
from nava3_bt.mapping.map_directory import FREE_THRESH, OCCUPIED_THRESH
from nava3_bt.ros2.settings import MAP_QOS, MAX_DOMAIN_ID, check_topic_name, dds_topic_name
from nava3_bt.yaml_document import DocumentProblem

OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
POLL_S = 0.05


def check_map_topic(name: str) -> str:
    try:
        return check_topic_name(name, "--from-topic")
    except DocumentProblem as problem:
        raise UserError(f"--from-topic: {problem.message}") from None


def domain_id_from(value: int | None, environment: str | None) -> int:
    """--domain-id, else ROS_DOMAIN_ID, else 0 (what every ROS 2 node does)."""
    if value is None and environment not in (None, ""):
        try:
            value = int(environment)
        except ValueError:
            raise UserError(f"ROS_DOMAIN_ID={environment!r} is not a domain id") from None
    value = 0 if value is None else value
    if not 0 <= value <= MAX_DOMAIN_ID:
        raise UserError(f"the DDS domain id must be 0..{MAX_DOMAIN_ID}, got {value}")
    return value


def receive_map(
    topic: str, *, domain_id: int, network_interface: str | None, timeout: float
) -> Any:
    """The first OccupancyGrid on `topic` within `timeout` s, or a MapError saying what was
    seen (no publisher, or one whose QoS cannot match a transient-local reader)."""
    from cyclonedds.core import DDSException
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from nava3_bt.ros2 import dds
    from nava3_bt.ros2.messages import message_types

    message_type = message_types()[OCCUPANCY_GRID]
    try:
        participant = dds.participant(domain_id, network_interface)
    except DDSException:  # cyclonedds says only "Non specific error": the NIC is the usual cause
        raise UserError(
            f"cannot start DDS on domain {domain_id} with network interface"
            f" {network_interface or '(automatic)'}: is that interface up (ip link)?"
        ) from None
    dds_topic = Topic(participant, dds_topic_name(topic), message_type)
    reader = DataReader(participant, dds_topic, qos=dds.dds_qos(MAP_QOS))
    try:
        deadline = time.monotonic() + timeout
        while True:
            for sample in reader.take(N=1):
                if isinstance(sample, message_type):
                    return sample
            if time.monotonic() >= deadline:
                break
            time.sleep(POLL_S)
        matched = reader.get_subscription_matched_status().total_count
        incompatible = reader.get_requested_incompatible_qos_status().total_count
    finally:
        for entity in (reader, dds_topic):  # as TopicEndpoints.close: reader, then topic
            with contextlib.suppress(Exception):
                entity.__del__()
    where = f"DDS domain {domain_id} on {network_interface or 'the default interface'}"
    if incompatible:
        seen = (
            f"{incompatible} publisher(s) found with a QoS that cannot match (a map is read"
            " reliable and transient local, as map_server publishes it)"
        )
    elif matched:
        seen = f"{matched} publisher(s) matched but sent nothing"
    else:
        seen = "no publisher of nav_msgs/OccupancyGrid on it (ROS_DOMAIN_ID, interface?)"
    raise MapError(f"no map on {topic} within {timeout:g} s ({where}): {seen}")


def _float32(value: float) -> float:
    """A float32 field as the decimal it was written as (0.05, not 0.0500000007)."""
    return float(str(np.float32(value)))


def grid_from_message(message: Any, topic: str) -> tuple[OccupancyGrid, dict[str, Any]]:
    """An OccupancyGrid message as our grid. ROS's data is row-major from the origin cell, row 0
    at the lowest y as ours; -1 unknown, 0..100 occupancy probability, read with map_server's
    thresholds (free below 19.6, occupied above 65, unknown between)."""
    info = message.info
    width, height, resolution = int(info.width), int(info.height), _float32(info.resolution)
    if width <= 0 or height <= 0 or not (math.isfinite(resolution) and resolution > 0):
        raise MapError(
            f"{topic}: an empty or broken map ({width} x {height} cells at {resolution} m)"
        )
    if width * height > MAX_MAP_PIXELS:
        raise MapError(f"{topic}: {width} x {height} cells is more than {MAX_MAP_PIXELS} cells")
    values = np.frombuffer(bytes(message.data), dtype=np.int8)
    if values.size != width * height:
        raise MapError(f"{topic}: {values.size} cells for a {width} x {height} map")
    if np.any((values < -1) | (values > 100)):
        raise MapError(f"{topic}: cell values outside -1..100 (not an occupancy grid)")
    q = info.origin.orientation
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    tilted = abs(q.x) > 1e-6 or abs(q.y) > 1e-6
    if tilted or abs(yaw) > 1e-6:
        raise MapError(
            f"{topic}: the map's origin is rotated (yaw {math.degrees(yaw):.2f} deg); the map"
            " code takes only axis-aligned grids: publish it with an unrotated origin"
        )
    cells = values.reshape(height, width).astype(np.int16)
    grid = np.full((height, width), UNKNOWN, dtype=np.int8)
    grid[(cells >= 0) & (cells < FREE_THRESH * 100)] = FREE
    grid[cells > OCCUPIED_THRESH * 100] = OCCUPIED
    frame = GridFrame(
        origin_x=float(info.origin.position.x),
        origin_y=float(info.origin.position.y),
        resolution=resolution,
        width=width,
        height=height,
    )
    stamp = message.header.stamp
    details = {
        "topic": topic,
        "frame_id": message.header.frame_id,
        "stamp": stamp.sec + stamp.nanosec * 1e-9,
        "cells_in_between": int(
            np.count_nonzero((cells >= FREE_THRESH * 100) & (cells <= OCCUPIED_THRESH * 100))
        ),
    }
    return OccupancyGrid(grid, frame), details
