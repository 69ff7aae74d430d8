"""Approach: drive to a stand-off pose facing the target with line of sight, within 1 m."""

from __future__ import annotations

import math

import numpy as np

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.navigation.drive import BaseNavigationDrive, PathDrive
from nava3_bt.navigation.pure_pursuit import turn_towards

TURN_TIMEOUT = 15.0  # s to face the target once there: longer means the base is not turning


class Approach(MissionLeaf):
    READS = ("target_position",)
    WRITES = ()

    def initialise(self) -> None:
        ctx = self.context
        self._target = self.bb.target_position
        pose = ctx.base.pose()
        # Searching stand-off candidates costs milliseconds: off the tick thread.
        self._search = ctx.compute.submit(
            "planner",
            "standoff",
            f"near {self._target}",
            self._standoff,
            self._target,
            (pose.x, pose.y),
        )
        self._drive: PathDrive | BaseNavigationDrive | None = None
        self._facing = False
        self._turn_started: float | None = None

    def _standoff(
        self, target: tuple[float, float], here: tuple[float, float]
    ) -> tuple[float, float] | None:
        """The reachable free point nearest the robot, `standoff` m from the target, in sight of it.

        The grid sees furniture as walls: a cup in the middle of a table has no free cell in
        grid sight. Then the nearest reachable point within the success radius will do; the
        camera, above the table top, still sees the cup.
        """
        ctx = self.context
        radius = ctx.settings.standoff
        reach = ctx.settings.success_radius - 0.05
        for radii, need_sight in (
            ((radius, radius + 0.1, radius - 0.1, radius + 0.2), True),
            (tuple(np.arange(radius, reach, 0.05)), False),
        ):
            candidates = []
            for r in radii:
                for angle in np.linspace(-math.pi, math.pi, 48, endpoint=False):
                    point = (target[0] + r * math.cos(angle), target[1] + r * math.sin(angle))
                    if not ctx.planner.reachable(here, point):
                        continue
                    if need_sight and not ctx.planner.line_of_sight(
                        point, target, ignore_radius=0.35
                    ):
                        continue
                    candidates.append((math.dist(point, here), point))
                if candidates:
                    return min(candidates)[1]
        return None

    def update(self) -> Status:
        if self._drive is None:
            if not self._search.done():
                self.feedback_message = "looking for a stand-off pose"
                return Status.RUNNING
            try:
                goal = self._search.result()
            except Exception as exc:  # the worker's search itself failed: say so, stop here
                return self.fail(f"stand-off search failed: {type(exc).__name__}: {exc}")
            if goal is None:
                x, y = self._target
                return self.fail(
                    f"no reachable stand-off pose in sight of the target at ({x:.2f}, {y:.2f})"
                )
            self._drive = self.path_drive()
            self._drive.start(goal)
        if not self._facing:
            outcome = self._drive.poll()
            self.feedback_message = f"approaching: {outcome.reason}"
            if outcome.status != Status.SUCCESS:
                return (
                    outcome.status
                    if outcome.status == Status.RUNNING
                    else self.fail(outcome.reason)
                )
            self._facing = True
        turn = turn_towards(self.context.base.pose(), self._target)
        if turn is not None:
            now = self.context.clock.now()
            if self._turn_started is None:
                self._turn_started = now
            elif now - self._turn_started > TURN_TIMEOUT:
                self.context.base.stop()
                return self.fail(f"could not turn to face the target within {TURN_TIMEOUT:g} s")
            self.context.base.set_velocity(0.0, turn)
            self.feedback_message = "turning to face the target"
            return Status.RUNNING
        self.context.base.stop()
        self.feedback_message = "at the target"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            if getattr(self, "_search", None) is not None:
                self._search.cancel()
            if getattr(self, "_drive", None) is not None:
                self._drive.cancel()
        self.context.base.stop()
