"""What the leaves of a mission share: drivers, models, the map, settings."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nava3_bt.clock import Clock
from nava3_bt.drivers.base import Base
from nava3_bt.drivers.camera import Camera
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.mapping.grid import GridFrame, OccupancyGrid
from nava3_bt.models.breaker import Breaker
from nava3_bt.models.interfaces import LocalView, PointingModel, ReasoningModel, RegionOption
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.obstacle_layer import ObstacleLayer
from nava3_bt.workers import WorkerPool


@dataclass(frozen=True)
class MissionSettings:
    # Panorama: 360 degrees in this many views; None: as many as the camera's horizontal
    # field of view needs for `scan_overlap_deg` between neighbours (nava3_bt/panorama.py).
    views_per_scan: int | None = None
    scan_overlap_deg: float = 10.0
    # Waypoint budget of a region: it is left sooner once `region_coverage` of its free floor
    # has been in view (mapping/seen_floor.py), or when the Reasoning-VLM says switch.
    waypoints_per_region: int = 6
    region_coverage: float = 0.8
    point_retries: int = 1  # extra tries when the Pointing-VLM's reply is unreadable
    standoff: float = 0.7  # m between the robot and the target point when approaching
    success_radius: float = 1.0  # m: NavA3's success distance
    mission_timeout: float = 900.0  # s of mission clock
    max_replans: int = 3  # replans after being blocked before a path counts as blocked
    local_view_radius: float = 4.0  # m of map around the robot in the local view
    seed: int = 0
    # A yes/no presence question before a detection is used; None: the pointer's default
    # (off for the sim pointer, on for the HTTP and local backends).
    verify_detections: bool | None = None
    # m: detections of one scan farther apart than this do not agree (behaviours/point_target.py)
    consistency_distance: float = 1.0
    use_base_navigation: bool = True  # a base with its own navigation gets the waypoints
    # Simulation: wall-clock s the sim clock may stand still for model calls, in all
    # (docs/reliability.md); None: as long as the mission timeout.
    model_budget: float | None = None


@dataclass
class MissionContext:
    """Dependencies injected into every leaf (py_trees leaves take them as keywords)."""

    base: Base
    camera: Camera
    reasoner: ReasoningModel
    pointer: PointingModel
    models: WorkerPool  # model calls, with any injected latency
    compute: WorkerPool  # planning and frame capture, off the tick thread
    clock: Clock
    grid: OccupancyGrid
    planner: GridPlanner
    regions: list[RegionOption]
    global_view: np.ndarray | None
    topdown: np.ndarray | None = None
    topdown_frame: GridFrame | None = None
    settings: MissionSettings = field(default_factory=MissionSettings)
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    # What depth saw while driving (None: no live sensing) and the robot's footprint radius.
    layer: ObstacleLayer | None = None
    robot_radius: float = 0.3
    # The base's velocity and acceleration limits: arcs are predicted with them (None: the
    # base follows a command at once).
    base_limits: BaseLimits | None = None
    # A leaf that finds the mission cannot go on (a tripped breaker) says why here; the
    # runner ends the mission with it after the tick.
    abort_reason: str = ""
    breakers: dict[str, Breaker] = field(default_factory=dict)

    def breaker(self, role: str, model: str) -> Breaker:
        """The consecutive-failure count of the `role` backend, kept across leaves and scans."""
        return self.breakers.setdefault(role, Breaker(role, model))

    def region(self, label: str) -> RegionOption | None:
        return next((r for r in self.regions if r.label == label), None)

    def local_view(
        self, visited: tuple[tuple[float, float], ...], region: RegionOption | None
    ) -> LocalView | None:
        """The unannotated top-down map around the robot, as the local policy sees it."""
        if self.topdown is None or self.topdown_frame is None:
            return None
        pose = self.base.pose()
        frame, radius = self.topdown_frame, self.settings.local_view_radius
        height = self.topdown.shape[0]
        col0 = max(0, int((pose.x - radius - frame.origin_x) / frame.resolution))
        col1 = min(frame.width, int((pose.x + radius - frame.origin_x) / frame.resolution))
        row_low = max(0, int((pose.y - radius - frame.origin_y) / frame.resolution))
        row_high = min(frame.height, int((pose.y + radius - frame.origin_y) / frame.resolution))
        image = self.topdown[height - row_high : height - row_low, col0:col1]
        origin = (
            frame.origin_x + col0 * frame.resolution,
            frame.origin_y + row_low * frame.resolution,
        )
        return LocalView(
            image=image,
            origin=origin,
            resolution=frame.resolution,
            robot=(pose.x, pose.y),
            visited=visited,
            region_polygon=region.polygon if region else (),
        )
