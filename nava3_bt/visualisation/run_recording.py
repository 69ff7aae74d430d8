"""Recorded runs (`nava3 run --record run.jsonl`): one JSON line per tick on which something
changed (node statuses and messages, blackboard keys, model calls with prompts and replies,
the pose), camera frames as PNG files beside it, and a reader for replays and reports.

Format (docs/debugging.md): a header line {"type": "header", "tree": [...], ...}, then tick
lines {"type": "tick", "tick", "time", "statuses", "messages", "blackboard", "model_calls",
"pose"} holding only what changed, then {"type": "end", "report": {...}}.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import py_trees

from nava3_bt.blackboard import KEYS, mission_value
from nava3_bt.errors import UserError
from nava3_bt.mission.context import MissionContext
from nava3_bt.redaction import redact_value
from nava3_bt.visualisation.tree_catalogue import walk


class ImageSink:
    """Writes each camera image once, as PNG under `folder`, and returns its relative path."""

    def __init__(self, folder: Path, relative_to: Path) -> None:
        self.folder = folder
        self.relative_to = relative_to
        self._saved: dict[int, str] = {}
        self._keep: list[np.ndarray] = []  # ids stay unique only while the arrays live

    def save(self, image: np.ndarray, stem: str) -> str:
        key = id(image)
        if key not in self._saved:
            self.folder.mkdir(parents=True, exist_ok=True)
            path = self.folder / f"{stem}-{len(self._saved):04d}.png"
            cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
            self._saved[key] = str(path.relative_to(self.relative_to))
            self._keep.append(image)
        return self._saved[key]


def to_jsonable(value: Any, images: ImageSink | None = None) -> Any:
    """Blackboard values as JSON: dataclasses by field, RGB images as file references, other
    arrays by shape, floats to 4 decimals."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return round(value, 4) if math.isfinite(value) else None
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, np.ndarray):
        if (
            images is not None
            and value.ndim == 3
            and value.shape[2] == 3
            and value.dtype == np.uint8
        ):
            return {"image": images.save(value, "frame")}
        return {"array": list(value.shape), "dtype": str(value.dtype)}
    if isinstance(value, np.generic):
        return to_jsonable(value.item(), images)
    if dataclasses.is_dataclass(value):
        out = {"_type": type(value).__name__}
        for f in dataclasses.fields(value):
            if f.name in ("depth", "instance_ids"):  # large, and a report needs neither
                continue
            out[f.name] = to_jsonable(getattr(value, f.name), images)
        return out
    if isinstance(value, dict):
        return {str(k): to_jsonable(v, images) for k, v in value.items()}
    if isinstance(value, list | tuple | set):
        return [to_jsonable(v, images) for v in value]
    return repr(value)


class RunRecorder:
    """A runner observer: `on_tick` after every tick writes what changed since the last line."""

    def __init__(
        self,
        path: Path,
        *,
        root: py_trees.behaviour.Behaviour,
        context: MissionContext,
        meta: dict,
        truth: Callable[[], dict[str, Any]] | None = None,
        navigation: Callable[[], dict[str, Any] | None] | None = None,
        sensing: Callable[[], dict[str, Any] | None] | None = None,
    ) -> None:
        """`truth`: in simulation, what only the simulator knows (true pose, people,
        contacts), recorded beside the estimate under "truth" for debugging and reports.
        `sensing`: what live sensing saw when it changed (`Mission.sensing_view`: each
        frame's virtual scan and match, the live layer's cells), under "sensing"."""
        self.sensing = sensing
        self.truth = truth
        self._truth: dict[str, Any] | None = None
        self.navigation = navigation  # the localiser and obstacle layer, when they change
        self._navigation: dict[str, Any] | None = None
        self.path = path
        self.root = root
        self.context = context
        self.images = ImageSink(path.parent / f"{path.stem}-images", path.parent)
        self.nodes = [info.node for info in walk(root)]
        self._statuses: dict[str, str] = {}
        self._messages: dict[str, str] = {}
        self._blackboard: dict[str, str] = {}
        self._calls_written: set[int] = set()
        self._tick = 0
        self._pose: tuple[float, float, float] | None = None
        self.lines: list[dict[str, Any]] = []
        try:
            # Only the file's own folder: a typo in a path must not create a tree of folders.
            path.parent.mkdir(exist_ok=True)
            self._file = path.open("w", encoding="utf-8")
        except OSError as error:
            raise UserError(
                f"cannot write the recording {path}: {error.strerror or error}"
            ) from None
        self._write(
            {
                "type": "header",
                "tree": [
                    {
                        "name": i.node.name,
                        "type": i.type_name,
                        "kind": i.kind,
                        "depth": i.depth,
                        "doc": i.doc,
                    }
                    for i in walk(root)
                ],
                "wall_start": round(time.time(), 3),  # epoch of mission time 0 (bag stamps)
                **meta,
            }
        )

    def _write(self, line: dict[str, Any]) -> None:
        self.lines.append(line)
        self._file.write(json.dumps(redact_value(line)) + "\n")  # no configured key on disk

    def on_tick(self, tick: int) -> None:
        self._tick = tick
        statuses = {n.name: n.status.value for n in self.nodes}
        messages = {n.name: n.feedback_message for n in self.nodes}
        changed_status = {k: v for k, v in statuses.items() if self._statuses.get(k) != v}
        changed_messages = {k: v for k, v in messages.items() if self._messages.get(k, "") != v}
        self._statuses, self._messages = statuses, messages
        changed_keys = {}
        for spec in KEYS:
            value = mission_value(spec.name)
            marker = _fingerprint(value)
            if self._blackboard.get(spec.name) != marker:
                self._blackboard[spec.name] = marker
                changed_keys[spec.name] = to_jsonable(value, self.images)
        calls = self._finished_calls()
        pose = self.context.base.pose()
        here = (round(pose.x, 3), round(pose.y, 3), round(pose.yaw, 3))
        moved = (
            self._pose is None
            or math.dist(here[:2], self._pose[:2]) > 0.02
            or abs(here[2] - self._pose[2]) > 0.02
        )
        if moved:
            self._pose = here
        truth = self._changed_truth()
        navigation = self.navigation() if self.navigation is not None else None
        if navigation == self._navigation:
            navigation = None
        else:
            self._navigation = navigation
        sensing = self.sensing() if self.sensing is not None else None
        if not (
            changed_status
            or changed_messages
            or changed_keys
            or calls
            or moved
            or truth
            or navigation
            or sensing
        ):
            return
        line: dict[str, Any] = {
            "type": "tick",
            "tick": tick,
            "time": round(self.context.clock.now(), 3),
        }
        if changed_status:
            line["statuses"] = changed_status
        if changed_messages:
            line["messages"] = changed_messages
        if changed_keys:
            line["blackboard"] = changed_keys
        if calls:
            line["model_calls"] = calls
        if moved:
            line["pose"] = list(here)
        if truth:
            line["truth"] = truth
        if navigation:
            line["navigation"] = navigation
        if sensing:
            line["sensing"] = sensing
        self._write(line)

    def _changed_truth(self) -> dict[str, Any] | None:
        """The truth when it moved by more than 2 cm (or a contact count changed)."""
        if self.truth is None:
            return None
        now = self.truth()
        last = self._truth
        if last is not None and now["contacts"] == last["contacts"]:
            moved = math.dist(now["pose"][:2], last["pose"][:2]) > 0.02 or any(
                math.dist(a, b) > 0.05 for a, b in zip(now["people"], last["people"], strict=True)
            )
            if not moved:
                return None
        self._truth = now
        return now

    def _finished_calls(self, everything: bool = False) -> list[dict[str, Any]]:
        """Model calls that returned since the last line (at the end: all, cancelled too)."""
        out = []
        for record in self.context.models.records:
            if id(record) in self._calls_written or not (record.finished or everything):
                continue
            self._calls_written.add(id(record))
            call = to_jsonable(record)
            if not record.finished:
                call["error"] = "cancelled before it ran"
            out.append(call)
        return out

    def finish(self, report: dict[str, Any]) -> None:
        leftover = self._finished_calls(everything=True)
        if leftover:
            now = round(self.context.clock.now(), 3)
            self._write({"type": "tick", "tick": self._tick, "time": now, "model_calls": leftover})
        self._write({"type": "end", "report": to_jsonable(report)})
        self._file.close()


def _fingerprint(value: Any) -> str:
    """Cheap change detection: identity for frozen dataclasses and arrays, repr otherwise."""
    if value is None or isinstance(value, bool | int | float | str):
        return repr(value)
    if isinstance(value, list | tuple) and all(
        isinstance(v, bool | int | float | str | tuple) for v in value
    ):
        return repr(value)
    return f"{type(value).__name__}@{id(value)}:{len(value) if hasattr(value, '__len__') else ''}"


@dataclass
class Recording:
    path: Path
    header: dict[str, Any]
    ticks: list[dict[str, Any]]
    end: dict[str, Any] | None = None
    states: list[dict[str, Any]] = field(default_factory=list)

    def state_at(self, index: int) -> dict[str, Any]:
        """Statuses, messages and blackboard as they stood after tick line `index`."""
        return self.states[index]

    def model_call_lines(self) -> list[int]:
        return [i for i, t in enumerate(self.ticks) if t.get("model_calls")]

    def failure_lines(self) -> list[int]:
        return [
            i
            for i, t in enumerate(self.ticks)
            if any(
                v == "FAILURE"
                for k, v in t.get("statuses", {}).items()
                if not _is_composite(self, k)
            )
        ]


def _is_composite(recording: Recording, name: str) -> bool:
    return any(n["name"] == name and n["kind"] != "leaf" for n in recording.header["tree"])


def read_recording(path: Path) -> Recording:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise UserError(f"{path}: cannot read the recording ({error.strerror or error})") from None
    lines = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            lines.append(json.loads(line))
        except json.JSONDecodeError as error:
            raise UserError(f"{path}:{number}: not a recording line ({error.msg})") from None
    return recording_from_lines(path, lines)


def recording_from_lines(path: Path, lines: list[dict[str, Any]]) -> Recording:
    """A Recording from its parsed lines (a file's, or a recorder's still in memory)."""
    if not lines or lines[0].get("type") != "header":
        raise UserError(f"{path}: not a nava3 recording (no header line)")
    ticks = [line for line in lines[1:] if line.get("type") == "tick"]
    end = next((line for line in lines if line.get("type") == "end"), None)
    recording = Recording(path=path, header=lines[0], ticks=ticks, end=end)
    state: dict[str, Any] = {
        "statuses": {},
        "messages": {},
        "blackboard": {},
        "pose": None,
        "time": 0.0,
    }
    for tick in ticks:
        state = {
            "statuses": {**state["statuses"], **tick.get("statuses", {})},
            "messages": {**state["messages"], **tick.get("messages", {})},
            "blackboard": {**state["blackboard"], **tick.get("blackboard", {})},
            "pose": tick.get("pose", state["pose"]),
            "time": tick["time"],
            "tick": tick["tick"],
        }
        recording.states.append(state)
    return recording
