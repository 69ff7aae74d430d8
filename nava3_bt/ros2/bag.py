"""rosbag2 recordings (MCAP) of a mission: the topics of nava3_bt.ros2.mission_topics.

The messages are our own CDR bytes (checked byte for byte against rosbags), and each
topic's schema is the distribution's standard message definition (rosbags generates it from
the .msg files ROS ships), so Foxglove and `ros2 bag` decode the bag without our help.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from nava3_bt.errors import UserError
from nava3_bt.ros2.messages import message_types
from nava3_bt.ros2.mission_topics import TOPICS, MissionTopics, Outgoing


class BagWriter:
    """An MCAP rosbag2 at `path` (a folder that must not exist yet, as ros2 bag wants)."""

    def __init__(self, path: Path, distro: str) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer, WriterError

        self.path = path
        self.types = message_types(distro)
        self.counts: dict[str, int] = {}
        if path.exists():
            raise UserError(f"{path} exists already: a rosbag2 is written into a new folder")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
            self._writer.open()
        except (OSError, WriterError) as error:
            raise UserError(f"cannot write the bag {path}: {error}") from None
        self._connections: dict[str, Any] = {}

    def write(self, topic: str, ros_type: str, message: Any, stamp_ns: int) -> None:
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._writer.add_connection(topic, ros_type, typestore=self.types.store)
            self._connections[topic] = connection
        self._writer.write(connection, stamp_ns, message.serialize())
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def close(self) -> None:
        if self._connections is not None:
            self._writer.close()
            self._connections = None


class BagRecorder:
    """A runner observer: every tick's changed messages into the bag (`--record-bag DIR`)."""

    def __init__(self, path: Path, *, mission: Any, distro: str) -> None:
        self.bag = BagWriter(path, distro)
        profile_ros2 = getattr(mission.profile, "ros2", None)
        frames = profile_ros2.frames if profile_ros2 else {"map": "map", "base": "base_link"}
        self.topics = MissionTopics(
            types=self.bag.types,
            root=mission.root,
            context=mission.context,
            annotated=mission.map.annotated,
            epoch=time.time(),
            frames=frames,
        )
        self.seconds = 0.0  # time spent recording, for the benchmark

    def on_tick(self, tick: int) -> None:
        began = time.perf_counter()
        self._write(self.topics.tick())
        self.seconds += time.perf_counter() - began

    def _write(self, outgoing: list[Outgoing]) -> None:
        for item in outgoing:
            self.bag.write(item.topic, TOPICS[item.topic][0], item.message, item.stamp_ns)

    def close(self) -> None:
        self._write(self.topics.final())
        self.bag.close()
