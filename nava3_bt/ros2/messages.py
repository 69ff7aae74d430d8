"""ROS 2 messages as cyclonedds IDL types, so plain DDS can talk to ROS 2 nodes without rclpy.

The types are generated from the message definitions `rosbags` carries for each ROS 2
distribution (the same .msg files ROS ships), not typed in by hand: a field can neither be
forgotten nor misordered. DDS names follow rosidl's mapping: `geometry_msgs/msg/Twist` is
the DDS type `geometry_msgs::msg::dds_::Twist_`, final extensibility, XCDR1 (plain CDR), as
rmw_cyclonedds and the Unitree SDK use. tests/test_ros2_messages.py checks every type's
bytes against rosbags' own CDR serialiser for Humble and Jazzy.

Byte sequences (`uint8[]`, `byte[]`, `int8[]`) are declared as ROS declares them but carried
as Python `bytes`: on the wire a CDR sequence of one-byte elements is the same, and a
640x480 image serialises in one copy instead of one struct-pack argument per byte.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from typing import Any

import cyclonedds.idl as idl
import cyclonedds.idl.annotations as annotate
import cyclonedds.idl.types as types

from nava3_bt.ros2.settings import DEFAULT_DISTRO, DISTROS

# What the executive publishes, subscribes to or records; their fields pull in the rest.
MESSAGE_TYPES = (
    "builtin_interfaces/msg/Time",
    "std_msgs/msg/Header",
    "std_msgs/msg/String",
    "geometry_msgs/msg/Twist",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/TransformStamped",
    "nav_msgs/msg/Odometry",
    "nav_msgs/msg/OccupancyGrid",
    "nav_msgs/msg/Path",
    "sensor_msgs/msg/Image",
    "sensor_msgs/msg/CameraInfo",
    "sensor_msgs/msg/CompressedImage",
    "tf2_msgs/msg/TFMessage",
    "visualization_msgs/msg/MarkerArray",
)

_BASE = {
    "bool": bool,
    "byte": types.byte,
    "char": types.uint8,  # rosidl maps ROS 2 `char` to an unsigned 8-bit integer
    "int8": types.int8,
    "uint8": types.uint8,
    "int16": types.int16,
    "uint16": types.uint16,
    "int32": types.int32,
    "uint32": types.uint32,
    "int64": types.int64,
    "uint64": types.uint64,
    "float32": types.float32,
    "float64": types.float64,
    "string": str,
}
_ONE_BYTE = ("byte", "uint8", "int8", "char")
_ZERO = {bool: False, str: ""}
# rosbags' Nodetype values (rosbags.interfaces.Nodetype): base, named type, array, sequence.
_BASE_NODE, _NAME_NODE, _ARRAY_NODE, _SEQUENCE_NODE = 1, 2, 3, 4


def typestore(distro: str = DEFAULT_DISTRO) -> Any:
    """rosbags' typestore of `distro` (the reference definitions and CDR serialiser)."""
    from rosbags.typesys import Stores, get_typestore

    if distro not in DISTROS:
        raise ValueError(f"unknown ROS 2 distribution {distro!r}: one of {', '.join(DISTROS)}")
    return get_typestore({"humble": Stores.ROS2_HUMBLE, "jazzy": Stores.ROS2_JAZZY}[distro])


def dds_type_name(ros_type: str) -> str:
    """rosidl's DDS name: `pkg/msg/Name` -> `pkg::msg::dds_::Name_`."""
    package, kind, name = ros_type.split("/")
    return f"{package}::{kind}::dds_::{name}_"


class MessageTypes:
    """The IDL classes of one distribution, by ROS type name: `types["nav_msgs/msg/Odometry"]`.

    `new(name, **fields)` builds a message with every other field zero, as rclpy does.
    """

    def __init__(self, distro: str = DEFAULT_DISTRO) -> None:
        self.distro = distro
        self.store = typestore(distro)
        self._classes: dict[str, type[idl.IdlStruct]] = {}
        for name in MESSAGE_TYPES:
            self._build(name)

    def __getitem__(self, ros_type: str) -> type[idl.IdlStruct]:
        return self._classes[ros_type]

    def __contains__(self, ros_type: str) -> bool:
        return ros_type in self._classes

    @property
    def names(self) -> list[str]:
        return list(self._classes)

    def new(self, ros_type: str, **fields: Any) -> Any:
        return self._classes[ros_type](**fields)

    def _build(self, ros_type: str) -> type[idl.IdlStruct]:
        if ros_type in self._classes:
            return self._classes[ros_type]
        annotations: dict[str, Any] = {}
        defaults: dict[str, Any] = {}
        for field_name, (node, description) in self.store.fielddefs[ros_type][1]:
            annotations[field_name], defaults[field_name] = self._field(node, description)
        declared = {
            n: a.sequence if isinstance(a, _ByteSequence) else a for n, a in annotations.items()
        }
        namespace = idl.IdlMeta.__prepare__(
            ros_type.rsplit("/", 1)[1], (idl.IdlStruct,), typename=dds_type_name(ros_type)
        )
        namespace["__annotations__"].update(declared)
        for field_name, factory in defaults.items():
            namespace[field_name] = dataclasses.field(default_factory=factory)
        cls = idl.IdlMeta(ros_type.rsplit("/", 1)[1], (idl.IdlStruct,), namespace)
        cls = dataclasses.dataclass(annotate.final(cls))
        byte_fields = [n for n, a in annotations.items() if isinstance(a, _ByteSequence)]
        if byte_fields:
            _serialise_as_bytes(cls, byte_fields)
        self._classes[ros_type] = cls
        return cls

    def _field(self, node: int, description: Any) -> tuple[Any, Any]:
        """(IDL annotation, default factory) of one field."""
        if node == _BASE_NODE:
            base = _BASE[description[0]]
            zero = _ZERO.get(base, 0.0 if description[0].startswith("float") else 0)
            return base, lambda zero=zero: zero
        if node == _NAME_NODE:
            cls = self._build(description)
            return cls, cls
        element, length = description
        if element[0] == _BASE_NODE and element[1][0] in _ONE_BYTE and node == _SEQUENCE_NODE:
            return _ByteSequence(_BASE[element[1][0]]), bytes
        inner, inner_default = self._field(*element)
        if node == _ARRAY_NODE:
            return types.array[inner, length], lambda: [inner_default() for _ in range(length)]
        bound = length or None
        return types.sequence[inner, bound] if bound else types.sequence[inner], list


class _ByteSequence:
    """Marks a one-byte sequence field: declared `sequence<uint8>` (what ROS declares, so the
    XTypes type object matches), carried as `bytes`."""

    def __init__(self, element: Any) -> None:
        self.sequence = types.sequence[element]


def _serialise_as_bytes(cls: type[idl.IdlStruct], fields: list[str]) -> None:
    """Swap cyclonedds' per-element machine for its bytes machine on `fields`: the same CDR
    (uint32 length, then the bytes), one copy instead of a struct.pack argument per byte."""
    from cyclonedds.idl._machinery import BytesMachine

    cls.__idl__.populate()
    for machine in (cls.__idl__.v1_machine, cls.__idl__.v2_machine):
        for name in fields:
            machine.members_machines[name] = BytesMachine()


@cache
def message_types(distro: str = DEFAULT_DISTRO) -> MessageTypes:
    """One set of classes per distribution and process (DDS matches topics by type)."""
    return MessageTypes(distro)
