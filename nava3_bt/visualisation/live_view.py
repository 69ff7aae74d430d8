"""The live view of `nava3 run` on a terminal: the tree with statuses, the key blackboard
values and the mission's progress, redrawn when they change (at most 10 times a second)."""

from __future__ import annotations

import math
import sys
import time
from typing import TextIO

import py_trees

from nava3_bt.blackboard import mission_value
from nava3_bt.mission.context import MissionContext
from nava3_bt.visualisation.tree_text import render

CLEAR = "\x1b[H\x1b[2J"


def key_values(context: MissionContext) -> list[str]:
    """The blackboard values a person watching wants: target, region, waypoint, points, pose."""
    get = mission_value
    goal, region, waypoint = get("goal"), get("region"), get("waypoint")
    detection, target = get("detection"), get("target_position")
    pose = context.base.pose()
    lines = [
        f"target    {goal.target_object!r} (query {goal.query!r})"
        if goal
        else "target    (reasoning)",
        f"region    {region.label}" if region else "region    -",
        f"waypoint  ({waypoint[0]:.2f}, {waypoint[1]:.2f})" if waypoint else "waypoint  -",
        (
            "points    "
            + ", ".join(f"({u:.0f}, {v:.0f})" for u, v in detection.points[:4])
            + (f" in view {detection.view_index + 1}" if detection else "")
        )
        if detection
        else "points    -",
        f"target at ({target[0]:.2f}, {target[1]:.2f})" if target else "target at -",
        f"pose      ({pose.x:.2f}, {pose.y:.2f}, {math.degrees(pose.yaw):.0f} deg)",
        f"visited   {', '.join(get('regions_visited') or []) or '-'}",
    ]
    return lines


class LiveView:
    def __init__(
        self,
        *,
        root: py_trees.behaviour.Behaviour,
        context: MissionContext,
        title: str,
        stream: TextIO | None = None,
        min_interval: float = 0.1,
    ) -> None:
        self.root = root
        self.context = context
        self.title = title
        self.stream = stream or sys.stdout  # at call time: the caller may have redirected it
        self.min_interval = min_interval
        self._last_text = ""
        self._last_draw = 0.0

    def frame(self, tick: int) -> str:
        head = f"{self.title}\nmission time {self.context.clock.now():7.1f} s   tick {tick}"
        body = render(self.root, details=False)
        return "\n".join([head, "", body, "", *key_values(self.context)])

    def on_tick(self, tick: int) -> None:
        now = time.monotonic()
        if now - self._last_draw < self.min_interval:
            return
        text = self.frame(tick)
        # The tick counter changes every tick; redraw only when something else did.
        if text.split("\n", 2)[2:] == self._last_text.split("\n", 2)[2:]:
            return
        self._last_text, self._last_draw = text, now
        self.stream.write(CLEAR + text + "\n")
        self.stream.flush()
