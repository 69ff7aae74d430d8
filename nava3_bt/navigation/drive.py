"""Drive the base along a planned path without blocking the tick.

`PathDrive.start()` submits planning to a worker; `poll()` follows the path and replans
when the base is blocked; `cancel()` stops the base. Leaves own one PathDrive each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import py_trees

from nava3_bt.clock import Clock
from nava3_bt.drivers.base import Base, NavigatingBase, NavigationState
from nava3_bt.frames import Pose2D
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.pure_pursuit import PurePursuit
from nava3_bt.workers import WorkerCall, WorkerPool

Status = py_trees.common.Status
Point2 = tuple[float, float]
STALL_SECONDS = 4.0  # no progress for this long counts as blocked
BACK_UP_SPEED = 0.15  # m/s
BACK_UP_SECONDS = 1.5


@dataclass
class DriveOutcome:
    status: Status
    reason: str = ""


class PathDrive:
    def __init__(
        self,
        *,
        base: Base,
        planner: GridPlanner,
        compute: WorkerPool,
        clock: Clock,
        max_replans: int,
    ) -> None:
        self.base = base
        self.planner = planner
        self.compute = compute
        self.clock = clock
        self.max_replans = max_replans
        self.goal: Point2 | None = None
        self._plan_call: WorkerCall | None = None
        self._follower: PurePursuit | None = None
        self._replans = 0
        self._backing_up_until: float | None = None
        self._best_remaining = math.inf
        self._last_progress = 0.0

    def start(self, goal: Point2) -> None:
        self.goal = goal
        self._replans = 0
        self._backing_up_until = None
        self._request_plan()

    def _request_plan(self) -> None:
        pose = self.base.pose()
        start = (pose.x, pose.y)
        self._follower = None
        self._plan_call = self.compute.submit(
            "planner", "plan", f"{start} -> {self.goal}", self.planner.plan, start, self.goal
        )

    def poll(self) -> DriveOutcome:
        if self._plan_call is not None:
            if not self._plan_call.done():
                return DriveOutcome(Status.RUNNING, "planning")
            call, self._plan_call = self._plan_call, None
            try:
                path = call.result()
            except Exception as exc:  # the planner raised in its worker: a failure, not a crash
                self.base.stop()
                return DriveOutcome(Status.FAILURE, f"planning failed: {type(exc).__name__}: {exc}")
            if not path:
                self.base.stop()
                return DriveOutcome(
                    Status.FAILURE, f"no path to ({self.goal[0]:.2f}, {self.goal[1]:.2f})"
                )
            self._follower = PurePursuit(path)
            self._best_remaining = math.inf
            self._last_progress = self.clock.now()
        assert self._follower is not None
        pose = self.base.pose()
        if self._follower.done(pose):
            self.base.stop()
            return DriveOutcome(Status.SUCCESS, "arrived")
        remaining = self._follower.remaining(pose)
        now = self.clock.now()
        if remaining < self._best_remaining - 0.05:
            self._best_remaining, self._last_progress = remaining, now
        if self._backing_up_until is not None:
            if now < self._backing_up_until:
                self.base.set_velocity(-BACK_UP_SPEED, 0.0)
                return DriveOutcome(Status.RUNNING, "backing away from an obstacle")
            self._backing_up_until = None
            self.base.stop()
            self._request_plan()
            return DriveOutcome(
                Status.RUNNING, f"blocked, replanning ({self._replans}/{self.max_replans})"
            )
        collided = self.base.health().collided
        if collided or now - self._last_progress > STALL_SECONDS:
            self.base.stop()
            if self._replans >= self.max_replans:
                return DriveOutcome(Status.FAILURE, "path blocked")
            self._replans += 1
            if collided:
                # Nav2's BackUp recovery: leave the contact before planning again.
                self._backing_up_until = now + BACK_UP_SECONDS
                return DriveOutcome(Status.RUNNING, "backing away from an obstacle")
            self._request_plan()
            return DriveOutcome(
                Status.RUNNING, f"stalled, replanning ({self._replans}/{self.max_replans})"
            )
        command = self._follower.command(pose)
        self.base.set_velocity(command.linear, command.angular, command.lateral)
        return DriveOutcome(Status.RUNNING, f"driving, {remaining:.1f} m to go")

    def cancel(self) -> None:
        if self._plan_call is not None:
            self._plan_call.cancel()
            self._plan_call = None
        self._follower = None
        self._backing_up_until = None
        self.base.stop()


class BaseNavigationDrive:
    """The PathDrive interface over a base that navigates by itself (`NavigatingBase`)."""

    def __init__(self, *, base: NavigatingBase, clock: Clock, timeout: float = 120.0) -> None:
        self.base = base
        self.clock = clock
        self.timeout = timeout
        self.goal: Point2 | None = None
        self._started = 0.0

    def start(self, goal: Point2) -> None:
        self.goal = goal
        pose = self.base.pose()
        # Arrive facing along the direction of travel, as a path follower would.
        heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        self.base.go_to(Pose2D(goal[0], goal[1], heading))
        self._started = self.clock.now()

    def poll(self) -> DriveOutcome:
        status = self.base.navigation_status()
        if status.state == NavigationState.SUCCEEDED:
            return DriveOutcome(Status.SUCCESS, "arrived")
        if status.state in (NavigationState.FAILED, NavigationState.CANCELED):
            return DriveOutcome(Status.FAILURE, f"the base's navigation gave up: {status.message}")
        if self.clock.now() - self._started > self.timeout:
            self.base.cancel_navigation()
            return DriveOutcome(
                Status.FAILURE, f"the base did not arrive within {self.timeout:g} s"
            )
        remaining = math.dist((self.base.pose().x, self.base.pose().y), self.goal or (0.0, 0.0))
        return DriveOutcome(Status.RUNNING, f"the base is navigating, {remaining:.1f} m to go")

    def cancel(self) -> None:
        self.base.cancel_navigation()
        self.base.stop()
