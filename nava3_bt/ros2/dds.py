"""DDS entities the way a ROS 2 node makes them: one participant per domain and process,
topics named `rt/...`, QoS from the profile, and callbacks on arrival for the drivers.

cyclonedds fixes a domain's configuration (its network interface) when the domain is first
created in a process, so the first user decides and a conflicting second one is refused.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from typing import Any

from cyclonedds.core import Listener, Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from nava3_bt.errors import UserError
from nava3_bt.ros2.settings import QosSettings, TopicSettings, dds_topic_name

_INTERFACE_CONFIG = """<?xml version="1.0" encoding="UTF-8" ?>
<CycloneDDS><Domain Id="any"><General><Interfaces>
<NetworkInterface name="{name}" priority="default" multicast="default"/>
</Interfaces></General></Domain></CycloneDDS>"""

_lock = threading.Lock()
_domains: dict[int, tuple[str | None, Domain | None, DomainParticipant]] = {}


def participant(domain_id: int, network_interface: str | None) -> DomainParticipant:
    """The process's participant on `domain_id` (created on first use)."""
    with _lock:
        if domain_id in _domains:
            interface, _, existing = _domains[domain_id]
            if interface != network_interface:
                raise UserError(
                    f"DDS domain {domain_id} is already set up on {interface!r} in this process;"
                    f" cannot also use it on {network_interface!r}"
                )
            return existing
        # Without an interface, cyclonedds reads CYCLONEDDS_URI or picks one itself, as ROS does.
        domain = (
            Domain(domain_id, _INTERFACE_CONFIG.format(name=network_interface))
            if network_interface
            else None
        )
        created = DomainParticipant(domain_id)
        _domains[domain_id] = (network_interface, domain, created)
        return created


def dds_qos(qos: QosSettings) -> Qos:
    reliability = (
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100))
        if qos.reliability == "reliable"
        else Policy.Reliability.BestEffort
    )
    durability = (
        Policy.Durability.TransientLocal
        if qos.durability == "transient_local"
        else Policy.Durability.Volatile
    )
    return Qos(reliability, durability, Policy.History.KeepLast(qos.depth))


class TopicEndpoints:
    """Topics, writers and readers on one participant; `close` deletes them all."""

    def __init__(self, domain_id: int, network_interface: str | None) -> None:
        self.participant = participant(domain_id, network_interface)
        self._topics: dict[str, Topic] = {}
        self._entities: list[Any] = []
        self._listeners: list[Listener] = []

    def _topic(self, settings: TopicSettings, message_type: type) -> Topic:
        name = dds_topic_name(settings.name)
        if name not in self._topics:
            self._topics[name] = Topic(self.participant, name, message_type)
        return self._topics[name]

    def writer(self, settings: TopicSettings, message_type: type) -> DataWriter:
        writer = DataWriter(
            self.participant, self._topic(settings, message_type), qos=dds_qos(settings.qos)
        )
        self._entities.append(writer)
        return writer

    def reader(
        self, settings: TopicSettings, message_type: type, on_message: Callable[[Any], None]
    ) -> DataReader:
        """A reader that calls `on_message(sample)` on cyclonedds' listener thread."""

        def on_data_available(_reader: DataReader) -> None:
            for sample in _reader.take(N=64):
                if isinstance(sample, message_type):  # not a writer's dispose/unregister
                    on_message(sample)

        listener = Listener(on_data_available=on_data_available)
        self._listeners.append(listener)  # alive for as long as the reader
        reader = DataReader(
            self.participant,
            self._topic(settings, message_type),
            qos=dds_qos(settings.qos),
            listener=listener,
        )
        self._entities.append(reader)
        return reader

    def close(self) -> None:
        # cyclonedds deletes the DDS entity in __del__ (once; a second call does nothing):
        # readers and writers first, then their topics, the participant stays for others.
        for entity in [*reversed(self._entities), *self._topics.values()]:
            with contextlib.suppress(Exception):  # already gone with its participant
                entity.__del__()
        self._entities.clear()
        self._topics.clear()


def matched_subscribers(writer: DataWriter) -> int:
    """How many readers currently match `writer` (a cmd_vel nobody listens to is a fault)."""
    return int(writer.get_publication_matched_status().current_count)


def stamp(now: float | None = None) -> tuple[int, int]:
    """builtin_interfaces/Time (sec, nanosec) of wall time `now` (ROS stamps are epoch time)."""
    ns = int((time.time() if now is None else now) * 1e9)
    return ns // 1_000_000_000, ns % 1_000_000_000
