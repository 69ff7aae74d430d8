"""`nava3 replay --to-bag run.jsonl DIR`: a `--record` JSONL recording as the MCAP rosbag2
`--record-bag` writes, on the same topics with the same messages where the recording has
the data, so a run recorded without the ros2 extra can still be opened in Foxglove.

From the recording: odometry at each recorded pose (the recorder keeps a pose when it moved
2 cm or 0.02 rad, not every tick), the path (at most 1 Hz, and once more at the end), the
markers, the scan views and the pointed view from the frame files beside the recording, and
the leaves' status lines. Not recorded, so not in the bag: the annotated map view and cmd_vel.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D
from nava3_bt.ros2 import mission_topics as mt
from nava3_bt.ros2.bag import BagWriter
from nava3_bt.ros2.settings import DEFAULT_FRAMES
from nava3_bt.visualisation.run_recording import Recording

CAMERA_FRAME = "camera_color_optical_frame"


def _image_path(value: Any) -> str | None:
    """The frame file of a recorded RGBDFrame/ScanView (`{"rgb": {"image": path}}`)."""
    if isinstance(value, dict) and "frame" in value:
        value = value["frame"]
    rgb = value.get("rgb") if isinstance(value, dict) else None
    return rgb.get("image") if isinstance(rgb, dict) else None


def _point(value: Any) -> tuple[float, float] | None:
    """A recorded (x, y) as MissionTopics rounds it; None when unset or not a point."""
    numbers = isinstance(value, list | tuple) and len(value) >= 2
    if numbers and all(isinstance(v, int | float) and math.isfinite(v) for v in value[:2]):
        return round(float(value[0]), 3), round(float(value[1]), 3)
    return None


def _views(board: dict[str, Any]) -> list[str]:
    scan = board.get("scan")
    return [p for p in (_image_path(v) for v in scan) if p] if isinstance(scan, list) else []


def _referenced_images(recording: Recording) -> list[str]:
    paths: list[str] = []
    for tick in recording.ticks:
        board = tick.get("blackboard", {})
        paths.extend(_views(board))
        detection = board.get("detection")
        if isinstance(detection, dict) and _image_path(detection.get("view")):
            paths.append(_image_path(detection.get("view")))
    return list(dict.fromkeys(paths))


def recording_epoch(recording: Recording) -> float:
    """Wall time of mission time 0: the header's, else (older recordings) the file's
    modification time less the last tick's mission time."""
    start = recording.header.get("wall_start")
    if isinstance(start, int | float) and math.isfinite(start):
        return float(start)
    last = recording.ticks[-1]["time"] if recording.ticks else 0.0
    return recording.path.stat().st_mtime - float(last)


class RecordingTopics(mt.TopicMessages):
    """A recording's tick lines as the Outgoing messages MissionTopics made live."""

    def __init__(self, recording: Recording, types: Any, frames: dict[str, str]) -> None:
        super().__init__(types, frames)
        self.recording = recording
        self.folder = recording.path.parent
        self.epoch = recording_epoch(recording)
        self.leaves = [n["name"] for n in recording.header["tree"] if n["kind"] == "leaf"]

    def read_rgb(self, relative: str) -> np.ndarray:
        path = self.folder / relative
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise UserError(f"{self.recording.path}: cannot read the recorded frame {path}")
        return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)

    def messages(self) -> Iterator[mt.Outgoing]:
        """Tick by tick, in MissionTopics' order (a tick's images are held, not the run's)."""
        last_path = -math.inf
        markers: tuple | None = None
        views_sent: set[str] = set()
        leaf_state: dict[str, tuple[str, str]] = {}
        perception = str(self.recording.header.get("perception") or "not recorded")
        for index, (tick, state) in enumerate(
            zip(self.recording.ticks, self.recording.states, strict=True)
        ):
            now_ns = int((self.epoch + float(tick["time"])) * 1e9)
            out: list[mt.Outgoing] = []

            def emit(topic: str, message: Any, now_ns: int = now_ns, out: list = out) -> None:
                out.append(mt.Outgoing(topic, message, now_ns))

            if index == 0:  # as MissionTopics: what pointed, first
                line = mt.perception_line(perception)
                emit(mt.STATUS, self.types.new("std_msgs/msg/String", data=line))

            board = state["blackboard"]
            if tick.get("pose") is not None:
                pose = Pose2D(*(float(v) for v in tick["pose"][:3]))
                emit(mt.ODOM, self.odometry(pose, now_ns))
                last = self._poses[-1][1] if self._poses else None
                if last is None or math.dist((pose.x, pose.y), (last.x, last.y)) > 0.02:
                    self._poses.append((now_ns, pose))
                    if now_ns / 1e9 - last_path >= mt.PATH_PERIOD:
                        last_path = now_ns / 1e9
                        emit(mt.PATH, self.path(now_ns))
            marker_state = tuple(
                _point(board.get(key)) for key in ("target_position", "waypoint", "planned_point")
            )
            if marker_state != markers:
                markers = marker_state
                emit(mt.MARKERS, self.marker_array(marker_state, now_ns))
            for relative in _views(board):
                if relative not in views_sent:
                    views_sent.add(relative)
                    emit(mt.VIEW, self.image(self.read_rgb(relative), now_ns, CAMERA_FRAME))
            detection = tick.get("blackboard", {}).get("detection")
            if isinstance(detection, dict) and _image_path(detection.get("view")):
                rgb = self.read_rgb(_image_path(detection["view"]))
                points = [p[:2] for p in detection.get("points") or [] if _point(p)]
                emit(mt.POINTED, self.image(mt.draw_points(rgb, points), now_ns, CAMERA_FRAME))
            for name in self.leaves:
                status = state["statuses"].get(name, "INVALID")
                leaf = (status, state["messages"].get(name, ""))
                if leaf_state.get(name) != leaf:
                    leaf_state[name] = leaf
                    line = mt.status_line(name, *leaf)
                    emit(mt.STATUS, self.types.new("std_msgs/msg/String", data=line))
            yield from out
        if self._poses:  # the whole path once more at the end, as MissionTopics.final
            end_ns = int((self.epoch + float(self.recording.ticks[-1]["time"])) * 1e9)
            yield mt.Outgoing(mt.PATH, self.path(end_ns), end_ns)


def recording_to_bag(recording: Recording, out: Path, *, distro: str) -> dict[str, int]:
    """Write `out` (a new folder) from `recording`; the messages written per topic. A frame
    file that is missing is named before the bag is started; a failure midway removes it."""
    if not recording.ticks:
        raise UserError(f"{recording.path}: the recording has no ticks")
    for relative in _referenced_images(recording):
        if not (recording.path.parent / relative).is_file():
            path = recording.path.parent / relative
            raise UserError(f"{recording.path}: the recorded frame {path} is missing")
    bag = BagWriter(out, distro)
    try:
        frames = {"map": DEFAULT_FRAMES["map"], "base": DEFAULT_FRAMES["base"]}
        for item in RecordingTopics(recording, bag.types, frames).messages():
            bag.write(item.topic, mt.TOPICS[item.topic][0], item.message, item.stamp_ns)
    except BaseException:
        bag.close()
        shutil.rmtree(out, ignore_errors=True)
        raise
    bag.close()
    return bag.counts
