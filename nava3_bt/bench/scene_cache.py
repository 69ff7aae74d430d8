"""Worlds, maps and planners built once per process: benchmark workers and task checks share
them read-only across episodes."""

from __future__ import annotations

from functools import cache

from shapely.geometry import Point

from nava3_bt.mapping.map_directory import MapBundle
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.sim_stubs.world import World
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map

ROBOT_RADIUS = 0.3  # the sim robot's


@cache
def world_and_map(name: str) -> tuple[World, MapBundle, GridPlanner]:
    world = load_world(name)
    world_map = build_map(world)
    return world, world_map, GridPlanner(world_map.grid, PlannerSettings(robot_radius=ROBOT_RADIUS))


def free_points_near(
    planner: GridPlanner, world: World, goal: str, radius: float
) -> list[tuple[float, tuple[float, float]]]:
    """(distance, point) for every free cell the robot fits on within `radius` of the goal."""
    footprint = world.solid(goal).footprint()
    xs, ys = planner.grid.frame.cell_centers()
    x0, y0, x1, y1 = footprint.buffer(radius).bounds
    window = (xs >= x0) & (xs <= x1) & (ys >= y0) & (ys <= y1) & planner.traversable
    points = [
        (footprint.distance(Point(x, y)), (float(x), float(y)))
        for x, y in zip(xs[window], ys[window], strict=True)
    ]
    return [p for p in points if p[0] <= radius]
