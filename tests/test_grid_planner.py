"""The grid planner's lengths: the shortest way the bench's SPL divides by."""

from __future__ import annotations

import itertools
import math

import pytest

from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.sim_stubs.world_file import load_world_file
from nava3_bt.sim_stubs.world_map import build_map
from tests.test_navigation import PARTITIONED_HALL  # 10 m x 4 m, a partition to y = 2.5


@pytest.fixture
def planner(write_world) -> GridPlanner:
    grid = build_map(load_world_file(write_world(PARTITIONED_HALL))).grid
    return GridPlanner(grid, PlannerSettings(robot_radius=0.3))


def _length(path: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in itertools.pairwise(path))


def test_the_geodesic_length_is_the_straight_line_across_open_floor(planner) -> None:
    """A* charges a diagonal step as much as a straight one: its path across the open hall
    zig-zags (9.7 m for 8 m once); the length SPL divides by must not."""
    assert planner.geodesic_length((1.0, 3.2), (9.0, 3.2)) == pytest.approx(8.0, abs=0.01)


def test_the_geodesic_length_rounds_the_partition_end_and_is_shorter_than_the_plan(
    planner,
) -> None:
    """Round the partition's end, the footprint keeping the planner's clearance (0.4 m
    from the wall's face): two straight legs by the corner, not the plan's way through the
    middle of the opening."""
    start, goal = (2.0, 1.0), (8.0, 1.0)
    length = planner.geodesic_length(start, goal)
    assert length is not None
    corner = (5.0, 2.5 + 0.4)  # the end's face, and the clearance beyond it
    legs = math.dist(start, corner) + math.dist(corner, goal)
    assert legs - 0.05 <= length <= legs + 0.15
    plan = planner.plan(start, goal)
    assert plan is not None and _length(plan) > length + 0.2


def test_a_goal_off_the_free_floor_has_no_geodesic_length(planner) -> None:
    assert planner.geodesic_length((2.0, 1.0), (5.0, -2.0)) is None  # beyond the south wall
