"""Our cyclonedds ROS 2 types against rosbags' independent CDR serialiser, byte for byte.

Every message type the executive uses (and every type nested in one) is filled with random
values, serialised by cyclonedds and by rosbags (Humble and Jazzy definitions), and the
bytes compared. Random strings of odd lengths and sequences of odd lengths exercise CDR's
alignment padding, where a hand-written serialiser usually goes wrong.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the ros2 extra is not installed")
pytest.importorskip("cyclonedds", reason="the ros2 extra is not installed")

from nava3_bt.ros2.messages import (
    DISTROS,
    MESSAGE_TYPES,
    MessageTypes,
    dds_type_name,
    message_types,
    typestore,
)

DTYPES = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


def _base_values(kind: str, count: int, rng: np.random.Generator) -> np.ndarray:
    dtype = DTYPES[kind]
    if kind == "bool":
        return rng.integers(0, 2, count).astype(bool)
    if kind.startswith("float"):
        return rng.normal(0.0, 100.0, count).astype(dtype)
    info = np.iinfo(dtype)
    return rng.integers(info.min, info.max, count, dtype=dtype, endpoint=True)


def _text(rng: np.random.Generator) -> str:
    return "".join(chr(c) for c in rng.integers(97, 123, int(rng.integers(0, 12))))


def sample(store: Any, ours: MessageTypes, ros_type: str, rng: np.random.Generator):
    """A random message as (our IDL instance, rosbags' message) holding the same values."""
    our_fields, ref_fields = {}, {}
    for name, (node, description) in store.fielddefs[ros_type][1]:
        our_fields[name], ref_fields[name] = _value(store, ours, node, description, rng)
    return ours.new(ros_type, **our_fields), store.types[ros_type](**ref_fields)


def _value(store, ours, node, description, rng):
    if node == 1:  # base type
        kind = description[0]
        if kind == "string":
            text = _text(rng)
            return text, text
        value = _base_values(kind, 1, rng)[0].item()
        return value, value
    if node == 2:  # nested message
        return sample(store, ours, description, rng)
    element, length = description
    count = length if node == 3 else int(rng.integers(0, 7))
    if element[0] == 1 and element[1][0] != "string":
        values = _base_values(element[1][0], count, rng)
        if element[1][0] in ("byte", "uint8", "int8", "char") and node == 4:
            return values.tobytes(), values
        return values.tolist(), values
    pairs = [_value(store, ours, *element, rng) for _ in range(count)]
    return [p[0] for p in pairs], [p[1] for p in pairs]


@pytest.mark.parametrize("distro", DISTROS)
def test_every_type_serialises_to_the_bytes_rosbags_writes(distro: str) -> None:
    store = typestore(distro)
    ours = MessageTypes(distro)
    assert set(MESSAGE_TYPES) <= set(ours.names)
    rng = np.random.default_rng(17)
    for ros_type in ours.names:  # the roots and every type nested in them
        for _ in range(5):
            mine, reference = sample(store, ours, ros_type, rng)
            expected = store.serialize_cdr(reference, ros_type)
            assert bytes(mine.serialize()) == bytes(expected), ros_type
            # and back: our reader understands rosbags' bytes
            again = type(mine).deserialize(bytes(expected))
            assert again.serialize() == mine.serialize(), ros_type


def test_dds_type_names_follow_rosidl() -> None:
    twist = message_types()["geometry_msgs/msg/Twist"]
    assert twist.__idl_typename__ == "geometry_msgs::msg::dds_::Twist_"
    assert dds_type_name("nav_msgs/msg/Odometry") == "nav_msgs::msg::dds_::Odometry_"


def test_a_new_message_is_zero_like_rclpy() -> None:
    odometry = message_types().new("nav_msgs/msg/Odometry")
    assert odometry.header.frame_id == "" and odometry.pose.pose.orientation.w == 0.0
    assert len(odometry.pose.covariance) == 36
    # plain CDR, little endian: the encapsulation header ROS 2 expects
    assert odometry.serialize()[:4] == b"\x00\x01\x00\x00"
