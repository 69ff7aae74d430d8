"""The mission on live ROS 2 topics (`--ros2-publish`, or `ros2: {publish: true}`): the
topics of nava3_bt.ros2.mission_topics, written on DDS for RViz, Foxglove or `ros2 topic`."""

from __future__ import annotations

import time
from typing import Any

from nava3_bt.ros2 import dds
from nava3_bt.ros2.messages import message_types
from nava3_bt.ros2.mission_topics import TOPICS, MissionTopics
from nava3_bt.ros2.settings import Ros2Settings, TopicSettings


class Ros2Publisher:
    """A runner observer: what changed after each tick goes out at once (writes do not block:
    reliable writers wait at most 100 ms, and only if a reader's queue is full)."""

    def __init__(self, *, mission: Any, settings: Ros2Settings) -> None:
        types = message_types(settings.distro)
        self._endpoints = dds.TopicEndpoints(settings.domain_id, settings.network_interface)
        self._writers = {
            topic: self._endpoints.writer(TopicSettings(topic, qos), types[ros_type])
            for topic, (ros_type, qos) in TOPICS.items()
        }
        self.topics = MissionTopics(
            types=types,
            root=mission.root,
            context=mission.context,
            annotated=mission.map.annotated,
            epoch=time.time(),
            frames=settings.frames,
        )
        self.published = 0

    def on_tick(self, tick: int) -> None:
        for item in self.topics.tick():
            self._writers[item.topic].write(item.message)
            self.published += 1

    def close(self) -> None:
        for item in self.topics.final():
            self._writers[item.topic].write(item.message)
        self._endpoints.close()


def publish_settings(mission: Any) -> Ros2Settings:
    """Where a mission publishes: the ros2 driver's own domain when it drives one (so the
    simulated robot's topics and the mission's are seen together), else the profile's."""
    settings = getattr(mission.context.base, "settings", None)
    if isinstance(settings, Ros2Settings):
        return settings
    return getattr(mission.profile, "ros2", None) or Ros2Settings()
