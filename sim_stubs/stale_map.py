"""A stale map: the building as it is today differs from the one the robot mapped.

Unmapped static obstacles (boxes, chairs, bags) stand on floor the robot would drive through,
and furniture has moved a little. The robot keeps the map of the nominal world; only the
simulator renders and collides with the changed one. Every draw comes from `rng`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage
from shapely.geometry import Point
from shapely.ops import unary_union

from nava3_bt.frames import Pose2D
from nava3_bt.mapping.grid import OCCUPIED, OccupancyGrid
from nava3_bt.mapping.raycast_views import polygon_mask
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.sim_stubs.conditions import StaleMapCondition
from nava3_bt.sim_stubs.world import Box, Solid, World

START_CLEARANCE = 1.5  # m from the start: a robot is switched on where it has room (and could see)
GOAL_CLEARANCE = 1.3  # m from the goal: the success radius plus the robot, never blocked
ON_PATH_SHARE = 0.5  # of the obstacles: on the shortest path to the goal, where one drives
UNMAPPED_PREFIX = "unmapped/"

KINDS = {  # category, height (m), colour, footprint aspect
    "box": ("cardboard box", (0.3, 0.7), (0.62, 0.46, 0.30), 1.0),
    "chair": ("chair", (0.8, 0.95), (0.30, 0.30, 0.34), 1.0),
    "bag": ("bag", (0.3, 0.5), (0.16, 0.22, 0.40), 0.6),
}


@dataclass(frozen=True)
class StaleWorld:
    world: World  # what the simulator renders and collides with
    unmapped: tuple[Solid, ...]  # obstacles the map does not have
    moved: tuple[str, ...]  # ids of furniture displaced from where the map has it
    grid: OccupancyGrid  # the map's grid with the changes drawn in (for people's paths)


def stale_world(
    world: World,
    condition: StaleMapCondition,
    rng: np.random.Generator,
    *,
    grid: OccupancyGrid,
    start: Pose2D,
    goal: str | None,
    robot_radius: float,
) -> StaleWorld:
    """`grid`: the robot's map of `world`; `goal`: the goal instance, kept reachable."""
    free_area = float((grid.data == 0).sum()) * grid.frame.resolution**2
    condition.check_capacity(free_area, robot_radius, world.name)
    goal_shape = world.solid(goal).footprint() if goal else None
    moved_solids, moved = _displace_furniture(world, condition, rng, goal)
    planner = GridPlanner(grid, PlannerSettings(robot_radius=robot_radius))
    goal_point = _goal_point(planner, goal_shape)
    wanted = round(condition.obstacles.draw(rng))
    solids = list(moved_solids)
    way = Passability(planner, start, goal_point)
    if not way.open(_footprints(solids, moved)):
        solids, moved = list(world.solids), []  # the moves closed the way: keep the furniture
    furniture = _footprints(solids, moved)

    def keeps_the_way(extra: list[Solid]) -> bool:
        return way.open(furniture + [s.footprint() for s in extra])

    unmapped = _place_obstacles(
        condition, rng, planner, start, goal_shape, goal_point, wanted, solids, keeps_the_way
    )
    changed = _with_footprints(grid, furniture + [s.footprint() for s in unmapped])
    return StaleWorld(
        world=dataclasses.replace(world, solids=tuple(solids + unmapped)),
        unmapped=tuple(unmapped),
        moved=tuple(moved),
        grid=changed,
    )


def _displace_furniture(
    world: World, condition: StaleMapCondition, rng: np.random.Generator, goal: str | None
) -> tuple[list[Solid], list[str]]:
    solids = list(world.solids)
    if condition.furniture_shift <= 0.0 and condition.furniture_rotation <= 0.0:
        return solids, []
    walls = unary_union([b.footprint() for w in world.walls for _, b in w.pieces()])
    objects = [s for s in world.solids if s.kind == "object" or s.inside]
    moved: list[str] = []
    object_footprints = [(o.id, o.footprint()) for o in objects]
    footprints = [s.footprint() for s in solids]
    for index, solid in enumerate(solids):
        if solid.kind != "furniture" or solid.id == goal or solid.inside:
            continue
        footprint = footprints[index]
        if any(footprint.intersects(f) for oid, f in object_footprints if oid != solid.id):
            continue  # something stands on it or in it: it stays where the map has it
        radius = condition.furniture_shift * math.sqrt(float(rng.random()))
        angle = float(rng.uniform(-math.pi, math.pi))
        turn = math.radians(float(rng.uniform(-1.0, 1.0)) * condition.furniture_rotation)
        box = solid.box
        shifted = dataclasses.replace(
            box,
            x=box.x + radius * math.cos(angle),
            y=box.y + radius * math.sin(angle),
            yaw=box.yaw + turn,
        )
        candidate = dataclasses.replace(solid, box=shifted)
        new = candidate.footprint()
        if new.intersects(walls) or any(
            new.intersects(f) for k, f in enumerate(footprints) if k != index
        ):
            continue
        if not any(a.shape.contains(new) for a in world.areas):
            continue
        solids[index] = candidate
        footprints[index] = new
        moved.append(solid.id)
    return solids, moved


def _goal_point(planner: GridPlanner, goal_shape) -> tuple[float, float] | None:
    if goal_shape is None:
        return None
    centre = goal_shape.centroid
    return planner.nearest_traversable((centre.x, centre.y), max_distance=1.2)


def _place_obstacles(
    condition: StaleMapCondition,
    rng: np.random.Generator,
    planner: GridPlanner,
    start: Pose2D,
    goal_shape,
    goal_point: tuple[float, float] | None,
    wanted: int,
    solids: list[Solid],
    keeps_the_way: Callable[[list[Solid]], bool],
) -> list[Solid]:
    """Obstacles one by one, each where it leaves the goal reachable (checked on the grid)."""
    path = planner.plan((start.x, start.y), goal_point) if goal_point else None
    taken = [s.footprint() for s in solids]
    placed: list[Solid] = []
    for k in range(wanted):
        kind = condition.kinds[int(rng.integers(len(condition.kinds)))]
        category, heights, color, aspect = KINDS[kind]
        side = condition.obstacle_size.draw(rng)
        size = (side, side * aspect, float(rng.uniform(*heights)))
        on_path = path is not None and len(path) > 2 and k < round(wanted * ON_PATH_SHARE)
        for _ in range(200):
            x, y = _candidate(rng, planner, path if on_path else None)
            box = Box(x, y, float(rng.uniform(-math.pi, math.pi)), 0.0, size)
            footprint = box.footprint()
            half_diagonal = 0.5 * math.hypot(size[0], size[1])
            if planner.grid.clearance_at(x, y) < half_diagonal + 0.05:
                continue  # touches a wall or mapped furniture
            if Point(start.x, start.y).distance(footprint) < START_CLEARANCE:
                continue
            if goal_shape is not None and goal_shape.distance(footprint) < GOAL_CLEARANCE:
                continue
            if any(footprint.distance(t) < 0.3 for t in taken):
                continue
            solid = Solid(
                id=f"{UNMAPPED_PREFIX}{kind}{k + 1}",
                category=category,
                kind="furniture",
                box=box,
                color=color,
            )
            if not keeps_the_way([*placed, solid]):
                continue
            placed.append(solid)
            taken.append(footprint)
            break
    return placed


def _candidate(
    rng: np.random.Generator, planner: GridPlanner, path: list[tuple[float, float]] | None
) -> tuple[float, float]:
    if path is not None:
        # Beyond the first and before the last metre of the path, a little off its line.
        inner = path[2:-2] or path
        x, y = inner[int(rng.integers(len(inner)))]
        return (x + float(rng.normal(0.0, 0.15)), y + float(rng.normal(0.0, 0.15)))
    x0, y0, x1, y1 = planner.grid.frame.bounds
    for _ in range(500):
        x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        if planner.is_traversable((x, y)):
            return (x, y)
    return (x0, y0)


def _footprints(solids: list[Solid], moved: list[str]):
    """Footprints of the furniture in its new place (old places stay occupied in the map:
    conservative for reachability)."""
    return [s.footprint() for s in solids if s.id in moved]


def _with_footprints(grid: OccupancyGrid, footprints) -> OccupancyGrid:
    """The map's grid with these footprints drawn in as occupied."""
    if not footprints:
        return grid
    mask = polygon_mask(grid.frame, [tuple(f.exterior.coords)[:-1] for f in footprints])
    data = grid.data.copy()
    data[mask] = OCCUPIED
    return OccupancyGrid(data=data, frame=grid.frame)


class Passability:
    """Whether the robot can still get from the start to the goal when footprints are added:
    the planner's traversable cells less the added footprints grown by the robot's radius
    and margin, then connectivity. A few ms a check (no distance transform per check)."""

    def __init__(
        self, planner: GridPlanner, start: Pose2D, goal: tuple[float, float] | None
    ) -> None:
        self.planner = planner
        self.frame = planner.grid.frame
        grow = planner.settings.robot_radius + planner.settings.safety_margin
        cells = math.ceil(grow / self.frame.resolution)
        self.kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * cells + 1, 2 * cells + 1))
        snapped = planner.nearest_traversable((start.x, start.y))
        self.cells = None
        if goal is not None and snapped is not None:
            self.cells = (self.frame.cell_of(*snapped), self.frame.cell_of(*goal))

    def open(self, footprints) -> bool:
        if self.cells is None:
            return True  # no goal to keep reachable
        traversable = self.planner.traversable
        if footprints:
            mask = polygon_mask(self.frame, [tuple(f.exterior.coords)[:-1] for f in footprints])
            grown = cv2.dilate(mask.astype(np.uint8), self.kernel) > 0
            traversable = traversable & ~grown
        a, b = self.cells
        if not (traversable[a] and traversable[b]):
            return False
        labels, _ = ndimage.label(traversable)
        return bool(labels[a] == labels[b])
