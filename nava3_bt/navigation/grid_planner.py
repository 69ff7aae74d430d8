"""Grid path planning for the base: obstacle inflation, A*, reachability, line of sight."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pyastar2d
from scipy import ndimage
from shapely.geometry import Point, Polygon

from nava3_bt.mapping.grid import OccupancyGrid

Point2 = tuple[float, float]

PULL_STRIDE = 4  # cells of a path skipped between the lines `_pulled` tries first


@dataclass(frozen=True)
class PlannerSettings:
    robot_radius: float = 0.3
    safety_margin: float = 0.1  # m added to the radius: cells closer than this are blocked
    comfort_distance: float = 0.6  # m from obstacles below which a cell costs extra
    comfort_weight: float = 4.0  # extra cost per cell at zero clearance (A* weights >= 1)
    waypoint_spacing: float = 0.15  # m between the points of a returned path


class GridPlanner:
    """Plans on an occupancy grid inflated by the robot's footprint.

    Unknown cells count as obstacles. Costs rise near obstacles so paths keep to the middle
    of corridors and doors instead of grazing walls. `clearance`: the metres each cell counts
    as keeping from what is not free, instead of the grid's own (some obstacles counted
    farther than they are: ObstacleLayer.squeeze_clearance).
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        settings: PlannerSettings | None = None,
        *,
        clearance: np.ndarray | None = None,
    ) -> None:
        self.grid = grid
        self.settings = settings or PlannerSettings()
        s = self.settings
        clearance = grid.clearance if clearance is None else clearance
        self.traversable = clearance >= s.robot_radius + s.safety_margin
        comfort = np.clip(1.0 - clearance / s.comfort_distance, 0.0, 1.0)
        weights = (1.0 + s.comfort_weight * comfort).astype(np.float32)
        weights[~self.traversable] = np.inf
        self._weights = weights
        # Connected free space, labelled once here so reachability checks in a tick are O(1);
        # connected as A* moves, diagonals included (a gap only a diagonal step passes, a
        # chair's corner 0.9 m from a door's jamb, was closed to a plan A* would have found).
        self._components, _ = ndimage.label(self.traversable, structure=np.ones((3, 3), bool))

    def _cell(self, point: Point2) -> tuple[int, int] | None:
        row, col = self.grid.frame.cell_of(*point)
        return (row, col) if self.grid.frame.contains_cell(row, col) else None

    def is_traversable(self, point: Point2) -> bool:
        cell = self._cell(point)
        return cell is not None and bool(self.traversable[cell])

    def in_open_floor(self, point: Point2) -> bool:
        """Whether the point lies in the largest connected free space: not in a pocket the
        robot's footprint cannot leave (an aisle between two rows of chairs)."""
        cell = self._cell(point)
        if cell is None or not self.traversable[cell]:
            return False
        if not hasattr(self, "_largest"):
            sizes = np.bincount(self._components.ravel())
            sizes[0] = 0  # label 0: not traversable
            self._largest = int(np.argmax(sizes))
        return bool(self._components[cell] == self._largest)

    def nearest_traversable(self, point: Point2, max_distance: float = 0.6) -> Point2 | None:
        """The traversable cell centre nearest to `point` within max_distance, if any."""
        cell = self._cell(point)
        if cell is not None and self.traversable[cell]:
            return point
        res = self.grid.frame.resolution
        reach = max(1, math.ceil(max_distance / res))
        row, col = self.grid.frame.cell_of(*point)
        r0, r1 = max(0, row - reach), min(self.grid.frame.height, row + reach + 1)
        c0, c1 = max(0, col - reach), min(self.grid.frame.width, col + reach + 1)
        window = self.traversable[r0:r1, c0:c1]
        if not window.any():
            return None
        rows, cols = np.nonzero(window)
        centers = np.stack(self.grid.frame.center_of(rows + r0, cols + c0), axis=1)
        distances = np.hypot(centers[:, 0] - point[0], centers[:, 1] - point[1])
        best = int(np.argmin(distances))
        if distances[best] > max_distance:
            return None
        return (float(centers[best, 0]), float(centers[best, 1]))

    def reachable(self, start: Point2, goal: Point2) -> bool:
        """Whether a path exists; the start is snapped to free space as `plan` does, since a
        robot that has just touched an obstacle stands closer to it than the inflation."""
        snapped = self.nearest_traversable(start)
        if snapped is None:
            return False
        a, b = self._cell(snapped), self._cell(goal)
        if a is None or b is None or not self.traversable[a] or not self.traversable[b]:
            return False
        return bool(self._components[a] == self._components[b])

    def _snapped_ends(
        self, start: Point2, goal: Point2
    ) -> tuple[tuple[tuple[int, int], tuple[int, int]], tuple[Point2, Point2]] | None:
        """The cells of start and goal snapped to free space, and the snapped points; None
        when either has no free space near or no way joins them."""
        snapped_start, snapped_goal = (
            self.nearest_traversable(start),
            self.nearest_traversable(goal),
        )
        if snapped_start is None or snapped_goal is None:
            return None
        a, b = self._cell(snapped_start), self._cell(snapped_goal)
        assert a is not None and b is not None
        if self._components[a] != self._components[b]:
            return None
        return (a, b), (snapped_start, snapped_goal)

    def plan(self, start: Point2, goal: Point2) -> list[Point2] | None:
        """A path of points from start to goal (both snapped to free space), or None."""
        ends = self._snapped_ends(start, goal)
        if ends is None:
            return None
        (a, b), (_, snapped_goal) = ends
        cells = pyastar2d.astar_path(self._weights, a, b, allow_diagonal=True)
        if cells is None:
            return None
        step = max(1, round(self.settings.waypoint_spacing / self.grid.frame.resolution))
        keep = list(range(0, len(cells), step))
        if keep[-1] != len(cells) - 1:
            keep.append(len(cells) - 1)
        path = [self.grid.frame.center_of(int(cells[i][0]), int(cells[i][1])) for i in keep]
        path[-1] = snapped_goal
        return path

    def geodesic_length(self, start: Point2, goal: Point2) -> float | None:
        """The length of the shortest way the footprint has from start to goal (both
        snapped to free space; None: no way), what SPL divides by. Not `plan`'s: that
        keeps to the middle of corridors, and pyastar2d charges a diagonal step as much as
        a straight one, so its staircases zig-zag at no cost (9.7 m of path for 8 m across
        an open hall). A* on the free space alone, then each stretch of its cells replaced
        by the straight line wherever that line stays in free space."""
        ends = self._snapped_ends(start, goal)
        if ends is None:
            return None
        (a, b), (snapped_start, snapped_goal) = ends
        free = np.where(self.traversable, 1.0, np.inf).astype(np.float32)
        cells = pyastar2d.astar_path(free, a, b, allow_diagonal=True)
        if cells is None:
            return None
        corners = self.grid.frame.centres_of(*_pulled(np.asarray(cells), self._line_free).T)
        corners[0], corners[-1] = snapped_start, snapped_goal
        return float(np.hypot(*np.diff(corners, axis=0).T).sum())

    def _line_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the straight line between two cells crosses traversable cells only
        (sampled every quarter cell)."""
        samples = max(2, math.ceil(float(np.hypot(*(b - a))) * 4.0))
        t = (np.arange(samples + 1) / samples)[:, None]
        rows, cols = np.rint(a + (b - a) * t).astype(int).T
        return bool(self.traversable[rows, cols].all())

    def sample_in_polygon(
        self, polygon: Polygon, rng: np.random.Generator, reachable_from: Point2, tries: int = 400
    ) -> Point2 | None:
        """A uniformly random traversable point inside polygon that the robot can reach."""
        x0, y0, x1, y1 = polygon.bounds
        for _ in range(tries):
            point = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
            if polygon.contains(Point(point)) and self.reachable(reachable_from, point):
                return point
        return None

    def line_of_sight(self, a: Point2, b: Point2, ignore_radius: float = 0.0) -> bool:
        """No occupied or unknown cell on the segment a-b, except within ignore_radius of b."""
        length = math.dist(a, b)
        steps = max(2, math.ceil(length / (0.5 * self.grid.frame.resolution)))
        for k in range(steps + 1):
            t = k / steps
            x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
            if math.hypot(b[0] - x, b[1] - y) <= ignore_radius:
                break
            if self.grid.value_at(x, y) != 0:
                return False
        return True


def _pulled(cells: np.ndarray, straight: Callable[[np.ndarray, np.ndarray], bool]) -> np.ndarray:
    """The corners (K, 2) left of a cell path (N, 2) when the way from each corner goes
    straight to the farthest cell of the path that `straight(a, b)` allows (a taut string
    within the path's way round the obstacles). Cells are tried from the path's end back,
    every STRIDE-th, then the ones between: nearer cells being reachable says nothing of
    farther ones (the line to a cell of a staircase by a corner cuts the corner)."""
    corners, i, n = [0], 0, len(cells)
    while i < n - 1:
        reached = i + 1
        for k in range(n - 1, i + 1, -PULL_STRIDE):
            if straight(cells[i], cells[k]):
                reached = k
                for farther in range(min(n - 1, k + PULL_STRIDE - 1), k, -1):
                    if straight(cells[i], cells[farther]):
                        reached = farther
                        break
                break
        corners.append(reached)
        i = reached
    return cells[corners]
