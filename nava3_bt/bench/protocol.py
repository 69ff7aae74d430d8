"""The evaluation protocol: episodes (task x start condition x method), their seeds and start
poses, and one episode run to a row of metrics (NE, SR, SPL, path, time, failure reason)."""

from __future__ import annotations

import hashlib
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from shapely.geometry import Point

from nava3_bt.bench.scene_cache import free_points_near, world_and_map
from nava3_bt.bench.task_file import Task
from nava3_bt.frames import Pose2D
from nava3_bt.mission.context import MissionSettings
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.sim_stubs.conditions import IDEAL, Conditions
from nava3_bt.sim_stubs.world import World

SINGLE_ROOM_MIN_DISTANCE = 2.0  # m from the goal when the world has one area only
TIMING_FIELDS = ("wall_time_s", "worker")  # differ run to run; everything else must not


@dataclass(frozen=True)
class Method:
    """One row of the results table: a tree variant with a reasoner and a pointer backend."""

    variant: str = "full"
    reasoner: str | None = None  # None: the models file's, else offline
    pointer: str | None = None  # None: the models file's, else sim
    conditions: str = IDEAL.name  # the real-world conditions' name (docs/conditions.md)

    @property
    def name(self) -> str:
        parts = [self.variant]
        if self.reasoner:
            parts.append(f"reasoner={self.reasoner}")
        if self.pointer:
            parts.append(f"pointer={self.pointer}")
        if self.conditions != IDEAL.name:  # ideal keeps the names (and keys) it always had
            parts.append(f"@{self.conditions}")
        return " ".join(parts)


@dataclass(frozen=True)
class EpisodeSpec:
    """Everything a worker process needs to run one episode (picklable)."""

    task: Task
    start_index: int
    seed: int
    method: Method
    models: dict[str, Any] = field(default_factory=dict)
    settings: MissionSettings = field(default_factory=MissionSettings)
    conditions: Conditions = IDEAL

    @property
    def key(self) -> str:
        return f"{self.method.name}|{self.task.id}|{self.start_index}"


def episode_seed(base_seed: int, task_id: str, start_index: int) -> int:
    """A seed from the names, not from the order: the same whatever the worker count."""
    digest = hashlib.sha256(f"{base_seed}/{task_id}/{start_index}".encode()).digest()
    return int.from_bytes(digest[:4], "big") & 0x7FFFFFFF


def goal_area(world: World, goal: str):
    centre = world.solid(goal).footprint().centroid
    inside = [a for a in world.areas if a.shape.contains(centre)]
    return min(inside, key=lambda a: a.shape.area) if inside else None


def sample_start(world: World, planner: GridPlanner, goal: str, seed: int) -> Pose2D:
    """A free pose anywhere on the open floor (the largest connected free space) outside the
    goal's area (single-room worlds: at least 2 m from the goal), heading uniform."""
    rng = np.random.default_rng(seed)
    area = goal_area(world, goal)
    footprint = world.solid(goal).footprint()
    single_room = len(world.areas) <= 1
    x0, y0, x1, y1 = world.footprint.bounds
    for _ in range(5000):
        x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        point = Point(x, y)
        # Not in a pocket the footprint cannot leave (the aisle between two rows of chairs):
        # from there no goal is reachable and the episode measures nothing.
        if not world.footprint.contains(point) or not planner.in_open_floor((x, y)):
            continue
        if single_room or area is None:
            if footprint.distance(point) < SINGLE_ROOM_MIN_DISTANCE:
                continue
        elif area.shape.contains(point):
            continue
        return Pose2D(x, y, float(rng.uniform(-math.pi, math.pi)))
    raise RuntimeError(f"no free start pose outside the goal's area in {world.name}")


def shortest_path_length(
    planner: GridPlanner, world: World, start: Pose2D, goal: str, radius: float
) -> float | None:
    """Path length from the start to the nearest free point within `radius` of the goal."""
    candidates = free_points_near(planner, world, goal, radius)
    if not candidates:
        return None
    # The free cell nearest the goal is not always the closest to reach; try the few nearest.
    best = None
    for _, point in sorted(candidates)[:: max(1, len(candidates) // 6)][:6]:
        length = planner.geodesic_length((start.x, start.y), point)
        if length is not None:
            best = length if best is None else min(best, length)
    return best


def run_episode(spec: EpisodeSpec) -> dict[str, Any]:
    """Run one episode in this process and return its row (episodes.jsonl)."""
    import os
    import time

    from nava3_bt.mission.sim import SimMission, SimMissionConfig

    began = time.perf_counter()
    world, world_map, planner = world_and_map(spec.task.world)
    start = sample_start(world, planner, spec.task.goal, spec.seed)
    mission = SimMission(
        SimMissionConfig(
            world=spec.task.world,
            instruction=spec.task.instruction,
            start=start,
            seed=spec.seed,
            variant=spec.method.variant,
            goal=spec.task.goal,
            reasoner=spec.method.reasoner,
            pointer=spec.method.pointer,
            models=spec.models,
            settings=spec.settings,
            conditions=spec.conditions,
        ),
        prebuilt=(world, world_map),
    )
    report = mission.run()
    shortest = shortest_path_length(
        planner, world, start, spec.task.goal, spec.settings.success_radius
    )
    travelled = report.path_length_m
    spl = (
        float(shortest / max(travelled, shortest))
        if report.success and shortest is not None and max(travelled, shortest) > 0
        else 0.0
    )
    return {
        "key": spec.key,
        "method": spec.method.name,
        "method_spec": asdict(spec.method),
        "task_id": spec.task.id,
        "scene": spec.task.scene,
        "world": spec.task.world,
        "instruction": spec.task.instruction,
        "goal": spec.task.goal,
        "start_index": spec.start_index,
        "seed": spec.seed,
        "start": report.start,
        "success": report.success,
        "navigation_error_m": report.navigation_error_m,
        "line_of_sight": report.line_of_sight,
        "spl": round(spl, 4),
        "path_length_m": travelled,
        "shortest_path_m": None if shortest is None else round(shortest, 3),
        "mission_time_s": report.mission_time_s,
        "failure_reason": report.failure_reason,
        "target_object": report.target_object,
        "target_instance": report.target_instance,
        "regions_visited": report.regions_visited,
        "model_calls": report.model_calls,
        "perception": report.perception,
        "conditions": report.conditions,
        "contacts": report.contacts,
        "pose_error_mean_m": report.pose_error_mean_m,
        "pose_error_p95_m": report.pose_error_p95_m,
        "pose_error_final_m": report.pose_error_final_m,
        "wall_time_s": round(time.perf_counter() - began, 3),
        "worker": os.getpid(),
    }
