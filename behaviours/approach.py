"""Approach: drive to a stand-off pose facing the target with line of sight, within 1 m."""

from __future__ import annotations

import math

import numpy as np

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.navigation.drive import BaseNavigationDrive, PathDrive
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.pure_pursuit import turn_towards

TURN_TIMEOUT = 15.0  # s to face the target once there: longer means the base is not turning
SIDES = 3  # approaches tried, each from another side, before the target counts as unreachable
SIDE_SEPARATION = math.radians(60.0)  # another side: this far around the target from a failed one
BEST_EFFORT = 0.5  # m beyond the success radius a last-resort stand-off may lie


class Approach(MissionLeaf):
    """Drive to a stand-off pose and face the target. When the way to it is blocked (an
    obstacle the map does not have), try again from another side of the target before the
    target counts as seen but not reached."""

    READS = ("target_position", "region")
    WRITES = ("regions_closed",)

    def initialise(self) -> None:
        ctx = self.context
        self._target = self.bb.target_position
        self._failed: list[float] = []  # bearings (from the target) of the sides that failed
        self._why = ""  # why the last side failed
        self._closed = False  # whether obstacles the map lacks closed the way to a side
        self._drive: PathDrive | BaseNavigationDrive | None = None
        self._facing = False
        self._turn_started: float | None = None
        self._search_standoffs(ctx.planner)

    def _search_standoffs(self, planner: GridPlanner) -> None:
        # Searching stand-off candidates costs milliseconds: off the tick thread.
        pose = self.context.base.pose()
        self._search = self.context.compute.submit(
            "planner",
            "standoff",
            f"near {self._target}",
            self._standoffs,
            self._target,
            (pose.x, pose.y),
            planner,
            self._tiers(),  # read here, on the tick thread: the worker sees no leaf state
        )

    def _standoffs(
        self,
        target: tuple[float, float],
        here: tuple[float, float],
        planner: GridPlanner,
        tiers: list[tuple[tuple[float, ...], bool]],
    ) -> list[tuple[float, float]]:
        """Reachable stand-off points, best first: `standoff` m from the target in sight of
        it, nearest the robot first; then any within the success radius; then, last, the
        reachable points nearest the target a little beyond it. `planner`: the map's, or,
        after a blocked side, one on the map with what the live layer has seen.

        The grid sees furniture as walls: a cup in the middle of a table has no free cell in
        grid sight. Then the nearest reachable point within the success radius will do; the
        camera, above the table top, still sees the cup. A machine at the back of a deep
        counter may have none: the closest the robot can get is the best it can do, and the
        projected point (on the object's near side) is not its footprint.
        """
        angles = np.linspace(-math.pi, math.pi, 48, endpoint=False)
        found: list[list[tuple[float, tuple[float, float]]]] = []
        for radii, need_sight in tiers:
            for r in radii:
                tier = []
                for angle in angles:
                    point = (target[0] + r * math.cos(angle), target[1] + r * math.sin(angle))
                    if not planner.reachable(here, point):
                        continue
                    if need_sight and not planner.line_of_sight(point, target, ignore_radius=0.35):
                        continue
                    tier.append((math.dist(point, here), point))
                found.append(sorted(tier))
        return [point for tier in found for _, point in tier]

    def _tiers(self) -> list[tuple[tuple[float, ...], bool]]:
        """Distances from the target to try, best first, and whether each needs grid sight."""
        settings = self.context.settings
        radius = settings.standoff
        reach = settings.success_radius - 0.05
        return [
            ((radius, radius + 0.1, radius - 0.1, radius + 0.2), True),
            (tuple(np.arange(radius, reach, 0.05)), False),
            (tuple(np.arange(reach + 0.05, reach + BEST_EFFORT, 0.05)), False),
        ]

    def _next_side(self, candidates: list[tuple[float, float]]) -> tuple[float, float] | None:
        """The best candidate at least SIDE_SEPARATION around the target from every failed side."""
        tx, ty = self._target
        for point in candidates:
            bearing = math.atan2(point[1] - ty, point[0] - tx)
            if all(
                abs(math.remainder(bearing - b, math.tau)) >= SIDE_SEPARATION for b in self._failed
            ):
                return point
        return None

    def update(self) -> Status:
        if self._drive is None and not self._facing:
            if not self._search.done():
                self.feedback_message = "looking for a stand-off pose"
                return Status.RUNNING
            try:
                candidates = self._search.result()
            except Exception as exc:  # the worker's search itself failed: say so, stop here
                return self.fail(f"stand-off search failed: {type(exc).__name__}: {exc}")
            goal = self._next_side(candidates)
            if goal is None and self._failed:
                return self._unreached(f"{self._why} (tried {len(self._failed)} sides)")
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
            if outcome.status == Status.RUNNING:
                return outcome.status
            if outcome.status != Status.SUCCESS:
                return self._another_side(outcome.reason, outcome.way_closed)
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

    def _another_side(self, reason: str, way_closed: bool) -> Status:
        """The way to this side failed: look for stand-offs again, on the map with what the
        live layer has seen since (the obstacle that blocked it), on another side."""
        assert self._drive is not None and self._drive.goal is not None
        gx, gy = self._drive.goal
        self._failed.append(math.atan2(gy - self._target[1], gx - self._target[0]))
        self._why = reason
        self._closed |= way_closed
        if len(self._failed) >= SIDES:
            return self._unreached(reason if SIDES == 1 else f"{reason} (tried {SIDES} sides)")
        self._drive.cancel()
        self._drive = None
        ctx = self.context
        planner = ctx.planner
        if ctx.layer is not None:
            planner = GridPlanner(ctx.layer.fused(ctx.clock.now()), ctx.planner.settings)
        self._search_standoffs(planner)
        self.feedback_message = f"approach blocked ({reason}); trying from another side"
        return Status.RUNNING

    def _unreached(self, reason: str) -> Status:
        """Seen, not reached: where live obstacles closed the way, the region is searched
        again later (a person in the door walks on; from another side a box may not be in
        the way)."""
        if self._closed:
            self.note_way_closed()
        return self.fail(reason)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            if getattr(self, "_search", None) is not None:
                self._search.cancel()
            if getattr(self, "_drive", None) is not None:
                self._drive.cancel()
        self.context.base.stop()
