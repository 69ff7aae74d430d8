"""Stub drivers and models for leaf tests: small, scripted, and honest about what they fake."""

from __future__ import annotations

import math
import threading

import numpy as np

from nava3_bt.clock import SimClock
from nava3_bt.drivers.base import Base, BaseHealth
from nava3_bt.drivers.camera import Camera, RGBDFrame
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D, wrap_angle
from nava3_bt.mapping.grid import FREE, OCCUPIED, GridFrame, OccupancyGrid
from nava3_bt.mission.context import MissionContext, MissionSettings
from nava3_bt.models.interfaces import (
    Decision,
    GoalInference,
    PointingModel,
    ReasoningModel,
    RegionOption,
)
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.workers import WorkerPool

STEP = 0.05  # s of stub time per velocity command
START = Pose2D(1.0, 1.0, 0.0)


class StubBase(Base):
    """Integrates each command for STEP seconds on a stub clock; records what it was told."""

    def __init__(self, clock: SimClock, pose: Pose2D = START) -> None:
        self.clock = clock
        self._pose = pose
        self.commands: list[tuple[float, float, float]] = []
        self.stops = 0
        self.estop = False
        self.closed = False

    def pose(self) -> Pose2D:
        return self._pose

    def set_velocity(self, linear: float, angular: float, lateral: float = 0.0) -> None:
        self.commands.append((linear, angular, lateral))
        p = self._pose
        self._pose = Pose2D(
            p.x + linear * math.cos(p.yaw) * STEP,
            p.y + linear * math.sin(p.yaw) * STEP,
            wrap_angle(p.yaw + angular * STEP),
        )
        self.clock.advance(STEP)

    def stop(self) -> None:
        self.stops += 1
        self.commands.append((0.0, 0.0, 0.0))
        self.clock.advance(STEP)

    @property
    def stopped(self) -> bool:
        return not self.commands or self.commands[-1] == (0.0, 0.0, 0.0)

    def health(self) -> BaseHealth:
        return BaseHealth(estop=self.estop)

    def close(self) -> None:
        self.closed = True
        self.stop()


class StubCamera(Camera):
    """A flat wall `depth` metres ahead, everywhere."""

    def __init__(self, clock: SimClock, depth: float = 2.0) -> None:
        self.clock = clock
        self.depth = depth
        self._intrinsics = CameraIntrinsics.d435i_color_640x480()
        self.captures = 0

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        self.captures += 1
        k = self._intrinsics
        return RGBDFrame(
            rgb=np.zeros((k.height, k.width, 3), np.uint8),
            depth=np.full((k.height, k.width), self.depth, np.float32),
            intrinsics=k,
            base_from_camera=CameraMount(height=1.0).base_from_camera(),
            timestamp=self.clock.now(),
        )

    def close(self) -> None:
        pass


class FixedReasoner(ReasoningModel):
    name = "fixed"

    def __init__(
        self,
        goal: GoalInference,
        decision: Decision | None = None,
        gate: threading.Event | None = None,
    ):
        self.goal = goal
        self.decision = decision or Decision("switch", "scripted")
        self.gate = gate  # when set, calls wait for it: a model that thinks for a while
        self.calls = 0

    def infer_goal(self, instruction, regions, global_view):
        self.calls += 1
        if self.gate is not None:
            self.gate.wait(5.0)
        return self.goal

    def decide(self, goal, region, history, local_view, waypoints_left):
        self.calls += 1
        return self.decision


class ScriptedPointer(PointingModel):
    """Replies from a script, one per call; the last reply repeats."""

    name = "scripted"

    def __init__(self, replies: list[str]) -> None:
        self.replies = list(replies)
        self.asked: list[str] = []

    def point(self, frame, query):
        self.asked.append(query)
        return self.replies.pop(0) if len(self.replies) > 1 else self.replies[0]

    def exploration_point(self, view, target):
        return "[]"


def open_room_grid(size: float = 10.0, resolution: float = 0.05) -> OccupancyGrid:
    """A walled square room, free inside."""
    frame = GridFrame.covering((0.0, 0.0, size, size), resolution)
    data = np.full((frame.height, frame.width), FREE, np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    return OccupancyGrid(data=data, frame=frame)


def make_context(
    *,
    reasoner: ReasoningModel | None = None,
    pointer: PointingModel | None = None,
    settings: MissionSettings | None = None,
    regions: list[RegionOption] | None = None,
) -> MissionContext:
    clock = SimClock()
    grid = open_room_grid()
    goal = GoalInference("cup", "cup", ("West",), "scripted")
    return MissionContext(
        base=StubBase(clock),
        camera=StubCamera(clock),
        reasoner=reasoner or FixedReasoner(goal),
        pointer=pointer or ScriptedPointer(["[]"]),
        models=WorkerPool(name="models"),
        compute=WorkerPool(name="compute"),
        clock=clock,
        grid=grid,
        planner=GridPlanner(grid),
        regions=regions
        or [
            RegionOption("West", "room", ((0.0, 0.0), (5.0, 0.0), (5.0, 10.0), (0.0, 10.0))),
            RegionOption("East", "room", ((5.0, 0.0), (10.0, 0.0), (10.0, 10.0), (5.0, 10.0))),
        ],
        global_view=None,
        settings=settings or MissionSettings(),
    )
