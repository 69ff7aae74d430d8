"""`nava3 replay --to-bag run.jsonl DIR`: a short coffee mission recorded both ways (`--record`
and `--record-bag`), the JSONL converted, and both bags read back with rosbags."""

from __future__ import annotations

import itertools
import json
import math
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the ros2 extra is not installed")
pytest.importorskip("cyclonedds", reason="the ros2 extra is not installed")

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from nava3_bt.cli import main
from nava3_bt.ros2 import mission_topics as mt

TEA_ROOM_DOOR = "9.5,5.6,90"  # a short coffee mission (as tests/test_tree_visualisation.py)
NOT_RECORDED = {mt.ANNOTATED, mt.CMD_VEL}


def _read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message by topic, decoded with only the bag's own schemas (as Foxglove does)."""
    with Reader(path) as bag:
        store = get_typestore(Stores.EMPTY)
        for connection in bag.connections:
            store.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
            assert connection.msgtype == mt.TOPICS[connection.topic][0]
        out: dict[str, list[tuple[int, object]]] = {c.topic: [] for c in bag.connections}
        for connection, stamp, raw in bag.messages():
            out[connection.topic].append((stamp, store.deserialize_cdr(raw, connection.msgtype)))
    return out


def _length(path) -> float:
    points = [(p.pose.position.x, p.pose.position.y) for p in path.poses]
    return sum(math.dist(a, b) for a, b in itertools.pairwise(points))


@pytest.fixture(scope="module")
def converted(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("run")
    start = ["--instruction", "I want a cup of coffee", "--start", TEA_ROOM_DOOR]
    recording, live = out / "run.jsonl", out / "live-bag"
    command = ["run", *start, "--view", "quiet", "--record", str(recording)]
    assert main([*command, "--record-bag", str(live)]) == 0
    assert main(["replay", "--to-bag", str(recording), str(out / "bag")]) == 0
    lines = [json.loads(line) for line in recording.read_text().splitlines()]
    return {
        "folder": out,
        "lines": lines,
        "bag": _read_bag(out / "bag"),
        "live": _read_bag(live),
    }


def test_the_bag_has_the_live_bags_topics_where_the_recording_has_the_data(converted) -> None:
    bag, live, lines = converted["bag"], converted["live"], converted["lines"]
    assert set(bag) == set(live) - NOT_RECORDED
    assert mt.POINTED in bag and mt.VIEW in bag  # the mission pointed at the coffee machine
    for topic in (mt.VIEW, mt.POINTED, mt.MARKERS, mt.STATUS):
        assert len(bag[topic]) == len(live[topic]), topic
    poses = [line for line in lines if line.get("pose")]
    assert len(bag[mt.ODOM]) == len(poses) < len(live[mt.ODOM])  # recorded poses, not ticks
    # the tree's status lines are the live ones, in order
    assert [m.data for _, m in bag[mt.STATUS]] == [m.data for _, m in live[mt.STATUS]]
    assert live[mt.STATUS][0][1].data == "perception: SIMULATED"  # what pointed, first
    # the path ends where the robot ended (its poses are 2 cm apart, as the live path's)
    _, path = bag[mt.PATH][-1]
    end = path.poses[-1].pose.position
    assert math.dist((end.x, end.y), poses[-1]["pose"][:2]) <= 0.02
    assert _length(path) == pytest.approx(_length(live[mt.PATH][-1][1]), rel=0.02)
    # the last markers: the target where the recording put it
    target = next(m for m in bag[mt.MARKERS][-1][1].markers if m.ns == "target")
    recorded = [line.get("blackboard", {}).get("target_position") for line in lines]
    recorded = [p for p in recorded if p][-1]
    assert (target.pose.position.x, target.pose.position.y) == pytest.approx(recorded, abs=1e-3)


def test_one_odometry_and_one_image_decode_to_what_was_recorded(converted) -> None:
    bag, lines, folder = converted["bag"], converted["lines"], converted["folder"]
    header = lines[0]
    first = next(line for line in lines if line.get("pose"))
    stamp, odom = bag[mt.ODOM][0]
    assert stamp == int((header["wall_start"] + first["time"]) * 1e9)
    assert (odom.header.stamp.sec * 10**9 + odom.header.stamp.nanosec) == stamp
    assert odom.header.frame_id == "map" and odom.child_frame_id == "base_link"
    x, y, yaw = first["pose"]
    position, q = odom.pose.pose.position, odom.pose.pose.orientation
    assert (position.x, position.y) == (x, y)
    assert 2.0 * math.atan2(q.z, q.w) == pytest.approx(yaw, abs=1e-9)

    scan = next(
        line["blackboard"]["scan"] for line in lines if line.get("blackboard", {}).get("scan")
    )
    frame_file = folder / scan[0]["frame"]["rgb"]["image"]
    expected = cv2.cvtColor(cv2.imread(str(frame_file)), cv2.COLOR_BGR2RGB)
    _, image = bag[mt.VIEW][0]
    assert image.encoding == "rgb8" and (image.height, image.width) == expected.shape[:2]
    assert image.step == image.width * 3
    pixels = image.data.reshape(image.height, image.width, 3)
    np.testing.assert_array_equal(pixels, expected)
    assert pixels.std() > 5.0  # a rendered view, not an empty buffer
    # and the live bag sent the same view: the PNG frame files are lossless
    np.testing.assert_array_equal(
        pixels, converted["live"][mt.VIEW][0][1].data.reshape(pixels.shape)
    )
    _, pointed = bag[mt.POINTED][0]
    live_pointed = converted["live"][mt.POINTED][0][1]
    np.testing.assert_array_equal(pointed.data, live_pointed.data)  # points drawn the same way


def test_a_missing_frame_or_an_existing_folder_is_one_line(
    converted, tmp_path: Path, capsys
) -> None:
    folder = converted["folder"]
    copy = tmp_path / "run.jsonl"
    shutil.copy(folder / "run.jsonl", copy)
    shutil.copytree(folder / "run-images", tmp_path / "run-images")
    (tmp_path / "run-images" / "frame-0001.png").unlink()
    assert main(["replay", "--to-bag", str(copy), str(tmp_path / "bag")]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("nava3: error:") and "frame-0001.png is missing" in error
    assert len(error.splitlines()) == 1 and not (tmp_path / "bag").exists()

    assert main(["replay", "--to-bag", str(folder / "run.jsonl"), str(folder / "bag")]) == 2
    assert "exists already" in capsys.readouterr().err
    assert main(["replay", str(copy), "--to-bag", str(copy), str(tmp_path / "b")]) == 2
    assert "give either RUN.jsonl or --to-bag" in capsys.readouterr().err
